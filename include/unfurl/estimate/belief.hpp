// The HMM belief P(A = a, G_t = g | e_1:t) over every candidate article and every grasp state
// (§IV; issue #4 §3: every state is tracked, none hand-picked).
//
// Storage: natural-log probabilities, one per (article, state), kept normalised (their
// log-sum-exp is 0) after every operation that changes them. Log space because the height and
// contour likelihoods of wrong states are far below the smallest double (e^(−800) is a routine
// Gaussian tail); a state with log-probability −∞ has no mass (pruned or impossible).
//
// Grasp states: while one gripper holds (GraspPhase::one_gripper) state s of article a is "vertex
// s held", N_a states per article, stored densely. While both hold (GraspPhase::two_grippers) a
// state is an ordered pair (vertex in the left gripper, vertex in the right gripper), N_a² per
// article; those are stored sparsely, as the list of pairs that the transition into the phase
// gave mass (every pair with mass is there: none is left out but by prune_by_mass). The API is
// written in (article, state index) → GraspState for both phases.
//
// Example usage:
//   std::vector<int> vertex_counts;  // one per candidate, in order
//   for (const auto& c : candidates) vertex_counts.push_back(c.vertex_count());
//   auto belief = Belief::uniform_one_gripper(vertex_counts);
//   apply_height_observation(belief, candidates, height_m, parameters);
//   apply_lowest_point_transition(belief, candidates, parameters);
//   belief.prune_by_mass();
//   auto best = belief.map();  // best.article, best.grasp.first_vertex
#pragma once

#include <span>
#include <vector>

#include "unfurl/core/result.hpp"

namespace unfurl::estimate {

// Pruning keeps at least this much of the mass (issue #4 §3): it drops the states whose total
// probability is ≤ 1e-9, smallest first. A state that small cannot become the MAP before many
// observations have pushed it up by ~20 nats, and a transition re-populates every state anyway.
inline constexpr double kPrunedMassBound = 1e-9;

enum class GraspPhase {
  one_gripper,   // state = the held vertex
  two_grippers,  // state = (vertex in the left gripper, vertex in the right gripper)
};

struct GraspState {
  // one_gripper: the held vertex (whichever gripper holds it, the paper's g^l).
  // two_grippers: the vertex in the robot's left gripper.
  int first_vertex = -1;
  // two_grippers: the vertex in the right gripper; −1 while one gripper holds.
  int second_vertex = -1;
  friend bool operator==(const GraspState&, const GraspState&) = default;
};

struct StateProbability {
  int article = 0;
  int state = 0;
  GraspState grasp;
  double probability = 0;
};

class Belief {
 public:
  // The paper's initial distribution: zero for every state but the one-gripper ones, uniform over
  // those. P(a, i) = 1 / (|A| · N_a): every article gets 1/|A| whatever its mesh resolution
  // (the paper's 1/(N|A|) when every mesh has N vertices). Every count must be positive.
  static Belief uniform_one_gripper(std::span<const int> vertex_counts);
  // A two-gripper belief with the given pairs and (unnormalised) log-probabilities per article;
  // normalised here. Fails when the sizes disagree, a pair repeats within an article or names a
  // vertex twice, or nothing has mass.
  static Result<Belief> two_grippers(std::vector<std::vector<GraspState>> pairs,
                                     std::vector<std::vector<double>> log_p);

  GraspPhase phase() const { return phase_; }
  int article_count() const { return static_cast<int>(log_p_.size()); }
  int state_count(int article) const { return static_cast<int>(log_p_.at(article).size()); }
  GraspState grasp_state(int article, int state) const;

  double log_probability(int article, int state) const { return log_p_.at(article).at(state); }
  double probability(int article, int state) const;
  // The update functions (transition, observations) write these and then call normalise().
  std::span<double> log_probabilities(int article) { return log_p_.at(article); }
  std::span<const double> log_probabilities(int article) const { return log_p_.at(article); }

  // Shifts every log-probability so they sum (in probability) to 1. Fails, leaving the belief
  // unchanged, when no state has mass or a log-probability is NaN or +∞.
  Status normalise();

  // P(a | e_1:t) for every article; sums to 1.
  std::vector<double> article_marginal() const;
  // The most probable (article, state); ties go to the lowest article, then the lowest state.
  StateProbability map() const;
  // The most probable state of the most probable article (by article_marginal(); ties to the
  // lowest): what the robot acts on. The joint MAP can sit in an article with less mass — an
  // article whose grasp states are few or alike concentrates its mass, one with many spreads it
  // (the world's infant pants, seed 14: marginal 0.518 against the bodysuit's 0.48, the joint
  // MAP a bodysuit state at 0.020) — and the plan is made for the article, so the article is
  // decided first, then its state (the Bayes decision for the article under 0–1 loss).
  StateProbability map_of_likeliest_article() const;
  // The k most probable states with mass, most probable first (fewer when fewer have mass).
  std::vector<StateProbability> top_k(int k) const;
  // −Σ p log p over the states with mass, in nats.
  double entropy_nats() const;
  // States with non-zero probability.
  size_t live_state_count() const;

  // Drops the least probable states, smallest first, while the dropped total stays ≤
  // `pruned_mass_bound` (so ≥ 1 − bound of the mass is kept), then renormalises. Never by count.
  // States equal in probability to within kTieTolerance (relative) go together or stay together,
  // so the same observations give the same belief whatever their rounding.
  // Returns the number of states dropped. In the two-gripper phase the dropped pairs are removed
  // from the lists (state indices change); in the one-gripper phase they stay, without mass.
  size_t prune_by_mass(double pruned_mass_bound = kPrunedMassBound);
  static constexpr double kTieTolerance = 1e-9;

 private:
  GraspPhase phase_ = GraspPhase::one_gripper;
  std::vector<std::vector<double>> log_p_;      // [article][state]
  std::vector<std::vector<GraspState>> pairs_;  // [article][state], two_grippers only
};

// log Σ exp(x) without overflow; −∞ for an empty or all −∞ input.
double log_sum_exp(std::span<const double> values);

}  // namespace unfurl::estimate
