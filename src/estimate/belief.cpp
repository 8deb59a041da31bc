#include "unfurl/estimate/belief.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "unfurl/core/strings.hpp"

namespace unfurl::estimate {

namespace {

constexpr double kNoMass = -std::numeric_limits<double>::infinity();

// Orders states most probable first, ties by (article, state), so results do not depend on the
// order states were visited in.
bool more_probable(const StateProbability& a, const StateProbability& b) {
  return std::tie(b.probability, a.article, a.state) < std::tie(a.probability, b.article, b.state);
}

}  // namespace

double log_sum_exp(std::span<const double> values) {
  double largest = kNoMass;
  for (double v : values) largest = std::max(largest, v);
  if (!std::isfinite(largest)) return largest;
  double sum = 0;
  for (double v : values) sum += std::exp(v - largest);
  return largest + std::log(sum);
}

Belief Belief::uniform_one_gripper(std::span<const int> vertex_counts) {
  if (vertex_counts.empty()) throw std::invalid_argument("uniform_one_gripper: no articles");
  Belief belief;
  belief.phase_ = GraspPhase::one_gripper;
  const double log_article = -std::log(double(vertex_counts.size()));
  for (int n : vertex_counts) {
    if (n <= 0) throw std::invalid_argument(cat("uniform_one_gripper: vertex count ", n));
    belief.log_p_.emplace_back(size_t(n), log_article - std::log(double(n)));
  }
  return belief;
}

Result<Belief> Belief::two_grippers(std::vector<std::vector<GraspState>> pairs,
                                    std::vector<std::vector<double>> log_p) {
  if (pairs.empty() || pairs.size() != log_p.size()) {
    return Error{cat("two-gripper belief: ", pairs.size(), " pair lists for ", log_p.size(),
                     " probability lists")};
  }
  for (size_t a = 0; a < pairs.size(); ++a) {
    if (pairs[a].size() != log_p[a].size()) {
      return Error{cat("two-gripper belief: article ", a, ": ", pairs[a].size(), " pairs, ",
                       log_p[a].size(), " probabilities")};
    }
    std::vector<GraspState> sorted = pairs[a];
    for (const auto& pair : sorted) {
      if (pair.first_vertex < 0 || pair.second_vertex < 0 ||
          pair.first_vertex == pair.second_vertex) {
        return Error{cat("two-gripper belief: article ", a, ": pair (", pair.first_vertex, ", ",
                         pair.second_vertex, ") is not two distinct vertices")};
      }
    }
    std::sort(sorted.begin(), sorted.end(), [](const GraspState& x, const GraspState& y) {
      return std::tie(x.first_vertex, x.second_vertex) < std::tie(y.first_vertex, y.second_vertex);
    });
    const auto repeated = std::adjacent_find(sorted.begin(), sorted.end());
    if (repeated != sorted.end()) {
      return Error{cat("two-gripper belief: article ", a, ": pair (", repeated->first_vertex, ", ",
                       repeated->second_vertex, ") listed twice")};
    }
  }
  Belief belief;
  belief.phase_ = GraspPhase::two_grippers;
  belief.pairs_ = std::move(pairs);
  belief.log_p_ = std::move(log_p);
  if (auto normalised = belief.normalise(); !normalised) return normalised.error();
  return belief;
}

GraspState Belief::grasp_state(int article, int state) const {
  if (state < 0 || state >= state_count(article)) {
    throw std::out_of_range(cat("grasp_state: state ", state, " of article ", article));
  }
  if (phase_ == GraspPhase::two_grippers) return pairs_[article][state];
  return GraspState{state, -1};
}

double Belief::probability(int article, int state) const {
  return std::exp(log_probability(article, state));
}

Status Belief::normalise() {
  double largest = kNoMass;
  for (const auto& row : log_p_) {
    for (double v : row) {
      if (std::isnan(v) || v == std::numeric_limits<double>::infinity()) {
        return Error{cat("belief: log-probability ", v, " (NaN or +inf) cannot be normalised")};
      }
      largest = std::max(largest, v);
    }
  }
  if (largest == kNoMass) return Error{"belief: no state has any mass left"};
  double sum = 0;
  for (const auto& row : log_p_) {
    for (double v : row) sum += std::exp(v - largest);
  }
  const double log_total = largest + std::log(sum);
  for (auto& row : log_p_) {
    for (double& v : row) v -= log_total;
  }
  return {};
}

std::vector<double> Belief::article_marginal() const {
  std::vector<double> marginal;
  marginal.reserve(log_p_.size());
  for (const auto& row : log_p_) marginal.push_back(std::exp(log_sum_exp(row)));
  return marginal;
}

StateProbability Belief::map() const {
  int best_article = 0, best_state = 0;
  double best = kNoMass;
  for (int a = 0; a < article_count(); ++a) {
    for (int s = 0; s < state_count(a); ++s) {
      if (log_p_[a][s] > best) best = log_p_[a][s], best_article = a, best_state = s;
    }
  }
  return {best_article, best_state, grasp_state(best_article, best_state), std::exp(best)};
}

StateProbability Belief::map_of_likeliest_article() const {
  const std::vector<double> marginal = article_marginal();
  const int article = static_cast<int>(
      std::distance(marginal.begin(), std::max_element(marginal.begin(), marginal.end())));
  int best_state = 0;
  double best = kNoMass;
  for (int s = 0; s < state_count(article); ++s) {
    if (log_p_[article][s] > best) best = log_p_[article][s], best_state = s;
  }
  return {article, best_state, grasp_state(article, best_state), std::exp(best)};
}

std::vector<StateProbability> Belief::top_k(int k) const {
  std::vector<StateProbability> live;
  for (int a = 0; a < article_count(); ++a) {
    for (int s = 0; s < state_count(a); ++s) {
      if (log_p_[a][s] > kNoMass) live.push_back({a, s, grasp_state(a, s), std::exp(log_p_[a][s])});
    }
  }
  const size_t keep = std::min(live.size(), size_t(std::max(k, 0)));
  std::partial_sort(live.begin(), live.begin() + keep, live.end(), more_probable);
  live.resize(keep);
  return live;
}

double Belief::entropy_nats() const {
  double entropy = 0;
  for (const auto& row : log_p_) {
    for (double v : row) {
      if (v > kNoMass) entropy -= std::exp(v) * v;
    }
  }
  return entropy;
}

size_t Belief::live_state_count() const {
  size_t live = 0;
  for (const auto& row : log_p_) {
    live += size_t(std::count_if(row.begin(), row.end(), [](double v) { return v > kNoMass; }));
  }
  return live;
}

size_t Belief::prune_by_mass(double pruned_mass_bound) {
  if (!(pruned_mass_bound >= 0 && pruned_mass_bound < 0.5)) {
    throw std::invalid_argument(
        cat("prune_by_mass: bound ", pruned_mass_bound, " not in [0, 0.5)"));
  }
  // Only a state whose own probability is within the bound can be dropped, so only those are
  // sorted (with every grasp state tracked, the rest can be millions).
  std::vector<StateProbability> small;
  for (int a = 0; a < article_count(); ++a) {
    for (int s = 0; s < state_count(a); ++s) {
      const double v = log_p_[a][s];
      if (v > kNoMass && std::exp(v) <= pruned_mass_bound) {
        small.push_back({a, s, {}, std::exp(v)});
      }
    }
  }
  std::sort(small.begin(), small.end(), [](const StateProbability& x, const StateProbability& y) {
    return more_probable(y, x);
  });
  double dropped_mass = 0;
  size_t dropped = 0;
  while (dropped < small.size() && dropped_mass + small[dropped].probability <= pruned_mass_bound) {
    dropped_mass += small[dropped].probability;
    ++dropped;
  }
  // States of equal probability are dropped all together or not at all: the cut does not fall
  // inside a block of ties (the uniform outlier parts make many), where rounding noise (1e-14
  // from one replay to the next) would pick which of them survive and change the belief.
  if (dropped < small.size()) {
    const double first_kept = small[dropped].probability;
    while (dropped > 0 && small[dropped - 1].probability >= first_kept * (1 - kTieTolerance)) {
      --dropped;
    }
  }
  for (size_t k = 0; k < dropped; ++k) log_p_[small[k].article][small[k].state] = kNoMass;
  if (phase_ == GraspPhase::two_grippers && dropped > 0) {
    for (size_t a = 0; a < log_p_.size(); ++a) {
      size_t kept = 0;
      for (size_t s = 0; s < log_p_[a].size(); ++s) {
        if (log_p_[a][s] == kNoMass) continue;
        log_p_[a][kept] = log_p_[a][s];
        pairs_[a][kept] = pairs_[a][s];
        ++kept;
      }
      log_p_[a].resize(kept);
      pairs_[a].resize(kept);
    }
  }
  // The bound is below 1/2, so at least one state keeps its mass and this cannot fail.
  if (dropped > 0) (void)normalise();
  return dropped;
}

}  // namespace unfurl::estimate
