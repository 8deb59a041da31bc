// §IV-A, the lowest-point regrasp: held by vertex i alone, the free gripper grasps the lowest
// point and the first gripper lets go. P(j is lowest | a, i held) = softmax_j(λ · d_ij), d_ij the
// simulated depth of j below i (HangingTable::depth); beyond the paper, mixed with a uniform row:
// (1 − ε_t) softmax_j(λ · d_ij) + ε_t / N (EstimatorParameters::lowest_point_outlier_fraction;
// ε_t = 0 is §IV-A exactly). The article marginal does not change.
#pragma once

#include <algorithm>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "unfurl/estimate/belief.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/estimate/estimator_parameters.hpp"

namespace unfurl::estimate {

// The present one-gripper hold, as the lowest-point transitions see it.
struct HangingHold {
  // The height the hold read, where one was applied (the folded hang, fold_probability).
  std::optional<double> height_m;
  // How far the floor lies below the holding gripper. The simulation has no floor: a garment it
  // hangs deeper lies on the floor there (jeans held by a hem hang ~1.7 m in it, the PR2 lifts
  // them to ~1.5 m), and its lowest point is any vertex that reaches the floor, so every depth
  // counts as at most this (floor_clamped_depth_m).
  double floor_below_m = std::numeric_limits<double>::infinity();
};

// d_ij as the transitions and the height model use it: min(d_ij, floor_below_m).
inline double floor_clamped_depth_m(const sim::HangingTable& hanging, int held, int other,
                                    double floor_below_m) {
  return std::min(double(hanging.depth(held, other)), floor_below_m);
}
// h_sim(i) the same way: min(h_sim(i), floor_below_m).
inline double floor_clamped_height_m(const sim::HangingTable& hanging, int held,
                                     double floor_below_m) {
  return std::min(double(hanging.height_m[size_t(held)]), floor_below_m);
}

// Row i of the transition matrix T_a: probabilities over j, summing to 1 (computed with the
// largest depth subtracted, so no exponent overflows whatever λ).
std::vector<double> lowest_point_row(const sim::HangingTable& hanging, int held,
                                     double lambda_per_m, double outlier_fraction = 0);

// Beyond §IV-A, the folded hang (EstimatorParameters::fold_shortfall_m): the probability φ_i that
// the garment hangs folded from vertex i, whose simulated line is `simulated_height_m` long, when
// its hold read `observed_height_m`. 0 without the fold part (fold_shortfall_m = +∞).
double fold_probability(double simulated_height_m, double observed_height_m,
                        const EstimatorParameters& parameters);

// The fold part's row for held vertex i and an observed height h: ∝ Φ((d_ij − (h − μ)) / σ_h),
// the vertices the simulation hangs at least h − μ below i, summing to 1 (uniform where every
// weight underflows). Throws std::out_of_range for a bad `held`.
std::vector<double> fold_row(const sim::HangingTable& hanging, int held, double observed_height_m,
                             const EstimatorParameters& parameters,
                             double floor_below_m = std::numeric_limits<double>::infinity());

// Row i of the whole model: (1 − ε_t)((1 − φ_i) softmax_j(λ · d_ij) + φ_i fold_row_i) + ε_t / N,
// φ_i from the hold's observed height where there is one (none: φ_i = 0, lowest_point_row
// above), every d_ij clamped at the floor below the hold.
std::vector<double> lowest_point_row(const sim::HangingTable& hanging, int held,
                                     const EstimatorParameters& parameters,
                                     const HangingHold& hold);

// P'(a, j) = Σ_i P(a, i) · T_a(i → j), rows computed on demand for the held states with mass
// only: O(live states × N) per article, no N×N matrix kept. `hold` is what is known of the hold
// (its height for EstimatorParameters::fold_shortfall_m, the floor below it). The belief
// must be in the one-gripper phase with one article per candidate, in order, of matching vertex
// counts (otherwise std::invalid_argument: a programming error). Afterwards the held vertex is
// the one just grasped.
void apply_lowest_point_transition(Belief& belief, std::span<const CandidateArticle> candidates,
                                   const EstimatorParameters& parameters,
                                   const HangingHold& hold = {});

enum class Gripper { left, right };

// §IV-C's entry into the two-gripper phase: held by vertex i alone in `holding`, the free gripper
// grasps the lowest point j and the first gripper keeps holding. P(a, i, j) = P(a, i) · T'_a(i →
// j), T' the lowest-point row with j = i left out (a gripper cannot take the vertex the other one
// holds) and renormalised (its uniform part ε_t / (N − 1)). The result is the two-gripper belief
// over every pair that gets mass, (i, j) stored as (left, right) = (i, j) when `holding` is the
// left gripper and (j, i) otherwise, then pruned by mass (kPrunedMassBound). The article marginal
// does not change. Same preconditions on `belief` as apply_lowest_point_transition.
// The row T'_a(i → ·) with the fold part and the floor as in lowest_point_row (`hold`).
Belief second_grasp_transition(const Belief& belief, std::span<const CandidateArticle> candidates,
                               const EstimatorParameters& parameters, Gripper holding,
                               const HangingHold& hold = {});
// Row i of that transition: probabilities over j, summing to 1, 0 for j = i.
std::vector<double> second_grasp_row(const sim::HangingTable& hanging, int held,
                                     const EstimatorParameters& parameters,
                                     const HangingHold& hold);

// Beyond the paper: the second grasp `depth_m` directly below the holding gripper instead of at
// the lowest point. Two lowest-point regrasps leave a t-shirt or a towel held by its extremes
// (cuff and hem, opposite corners), whose two-point hang is too deep for the draw back and too
// wide for the side drag (plan/lay_down_motion.hpp); a pair ~0.3 m apart on the cloth can be
// spread taut within the side drag's 0.44 m and laid down.
// What hangs depth_m below the held vertex i lies at least depth_m from it along the cloth (no
// path is shorter than the straight line) and not much farther unless the cloth folds on the
// way; in the hanging table's vertical-line optimum d_ij ≈ σ·D_ij. So j weighs 1 for d_ij in
// [depth_m, max_depth_ratio·depth_m] and falls off as a Gaussian of edge_sigma_m outside; which
// of that ring was caught is the two-point view's to tell.
struct BelowHolderGrasp {
  double depth_m = 0.30;
  double max_depth_ratio = 1.3;
  double edge_sigma_m = 0.03;
};

// Row i: probabilities over j, summing to 1, j = i excluded (the holder has it), mixed with the
// uniform outlier row as the lowest-point row is. Throws std::out_of_range for a bad `held`,
// std::invalid_argument for a non-positive depth, sigma or a ratio below 1 (programming errors:
// the configuration is checked where it is loaded).
std::vector<double> below_holder_row(const sim::HangingTable& hanging, int held,
                                     const BelowHolderGrasp& grasp, double outlier_fraction = 0);

// As second_grasp_transition with below_holder_row for the lowest-point row; same
// preconditions, gripper order and pruning.
Belief below_holder_transition(const Belief& belief, std::span<const CandidateArticle> candidates,
                               const EstimatorParameters& parameters, Gripper holding,
                               const BelowHolderGrasp& grasp);

// Beyond the paper: both grippers held, `released` let go and the other kept its grasp. The
// one-gripper belief over the kept gripper's vertex is the two-gripper belief's marginal,
// P(a, i) = Σ_j P(a, (i, j)) for the left gripper kept, Σ_j P(a, (j, i)) for the right — nothing
// is learnt by letting go. unfurld views the lowest-point pair first (the paper's §IV-C: which
// pair is held is clear from it, which gripper holds which end less so) and then lets one end go
// for the below-holder grasp (daemon_config.hpp, hang.lowest_pair_view). Throws
// std::invalid_argument unless `belief` is a two-gripper belief over `candidates`.
Belief release_transition(const Belief& belief, std::span<const CandidateArticle> candidates,
                          Gripper released);

}  // namespace unfurl::estimate
