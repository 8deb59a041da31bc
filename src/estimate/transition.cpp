#include "unfurl/estimate/transition.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include "check_candidates.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::estimate {

namespace {

// Writes the unnormalised row exp(λ(d_ij − max_k d_ik)) into `row` and returns its sum (≥ 1: the
// deepest vertex contributes e^0).
double exponentiated_row(const sim::HangingTable& hanging, int held, double lambda_per_m,
                         std::vector<double>& row,
                         double floor_below_m = std::numeric_limits<double>::infinity()) {
  const int n = hanging.vertex_count;
  const float* depth = &hanging.depth_m[size_t(held) * size_t(n)];
  const double deepest = std::min(double(*std::max_element(depth, depth + n)), floor_below_m);
  row.resize(size_t(n));
  double sum = 0;
  for (int j = 0; j < n; ++j) {
    row[j] = std::exp(lambda_per_m * (std::min(double(depth[j]), floor_below_m) - deepest));
    sum += row[j];
  }
  return sum;
}

void check_held(const sim::HangingTable& hanging, int held, const char* caller) {
  if (held < 0 || held >= hanging.vertex_count) {
    throw std::out_of_range(cat(caller, ": held vertex ", held, " of ", hanging.vertex_count));
  }
}

// Writes the fold part's row for `held` into `row` (sums to 1).
void fill_fold_row(const sim::HangingTable& hanging, int held, double observed_height_m,
                   const EstimatorParameters& parameters, double floor_below_m,
                   std::vector<double>& row) {
  const int n = hanging.vertex_count;
  const double lifted_to_m = observed_height_m - parameters.mu_m;
  row.resize(size_t(n));
  double sum = 0;
  for (int j = 0; j < n; ++j) {
    // Φ(z) = erfc(−z/√2)/2.
    const double z = (floor_clamped_depth_m(hanging, held, j, floor_below_m) - lifted_to_m) /
                     parameters.sigma_h_m;
    row[size_t(j)] = 0.5 * std::erfc(-z / std::numbers::sqrt2);
    sum += row[size_t(j)];
  }
  for (double& p : row) p = sum > 0 ? p / sum : 1.0 / n;
}

// Writes row i of the model without the outlier part, (1 − φ_i) softmax + φ_i fold (sums to 1);
// `fold` is scratch.
void fill_row_without_outliers(const sim::HangingTable& hanging, int held,
                               const EstimatorParameters& parameters, const HangingHold& hold,
                               std::vector<double>& row, std::vector<double>& fold) {
  const double sum =
      exponentiated_row(hanging, held, parameters.lambda_per_m, row, hold.floor_below_m);
  const double simulated_m = floor_clamped_height_m(hanging, held, hold.floor_below_m);
  const double phi =
      hold.height_m ? fold_probability(simulated_m, *hold.height_m, parameters) : 0.0;
  if (phi > 0) fill_fold_row(hanging, held, *hold.height_m, parameters, hold.floor_below_m, fold);
  for (size_t j = 0; j < row.size(); ++j) {
    row[j] = (1 - phi) * row[j] / sum + (phi > 0 ? phi * fold[j] : 0.0);
  }
}

}  // namespace

double fold_probability(double simulated_height_m, double observed_height_m,
                        const EstimatorParameters& parameters) {
  if (!std::isfinite(parameters.fold_shortfall_m)) return 0;
  const double shortfall_m = simulated_height_m + parameters.mu_m - observed_height_m;
  return 1 /
         (1 + std::exp(-(shortfall_m - parameters.fold_shortfall_m) / parameters.fold_softness_m));
}

std::vector<double> fold_row(const sim::HangingTable& hanging, int held, double observed_height_m,
                             const EstimatorParameters& parameters, double floor_below_m) {
  check_held(hanging, held, "fold_row");
  std::vector<double> row;
  fill_fold_row(hanging, held, observed_height_m, parameters, floor_below_m, row);
  return row;
}

std::vector<double> lowest_point_row(const sim::HangingTable& hanging, int held,
                                     const EstimatorParameters& parameters,
                                     const HangingHold& hold) {
  check_held(hanging, held, "lowest_point_row");
  std::vector<double> row, fold;
  fill_row_without_outliers(hanging, held, parameters, hold, row, fold);
  const double outlier = parameters.lowest_point_outlier_fraction;
  for (double& p : row) p = (1 - outlier) * p + outlier / double(row.size());
  return row;
}

std::vector<double> lowest_point_row(const sim::HangingTable& hanging, int held,
                                     double lambda_per_m, double outlier_fraction) {
  check_held(hanging, held, "lowest_point_row");
  std::vector<double> row;
  const double sum = exponentiated_row(hanging, held, lambda_per_m, row);
  const double uniform = outlier_fraction / double(row.size());
  for (double& p : row) p = (1 - outlier_fraction) * p / sum + uniform;
  return row;
}

void apply_lowest_point_transition(Belief& belief, std::span<const CandidateArticle> candidates,
                                   const EstimatorParameters& parameters, const HangingHold& hold) {
  detail::check_one_gripper_belief(belief, candidates, "apply_lowest_point_transition");
  std::vector<double> row, fold, next;
  for (int a = 0; a < belief.article_count(); ++a) {
    const auto& hanging = candidates[a].hanging;
    std::span<double> log_p = belief.log_probabilities(a);
    // Mix in probability space relative to the article's largest state: states more than ~745
    // nats below it underflow to 0 there, which is below any mass that can matter. The article's
    // own log-mass is added back, so the marginal P(a) is unchanged (§IV-A).
    const double largest = *std::max_element(log_p.begin(), log_p.end());
    if (largest == -std::numeric_limits<double>::infinity()) continue;
    const double outlier = parameters.lowest_point_outlier_fraction;
    next.assign(log_p.size(), 0.0);
    double total_weight = 0;
    for (size_t i = 0; i < log_p.size(); ++i) {
      const double weight = std::exp(log_p[i] - largest);
      if (weight == 0) continue;
      total_weight += weight;
      fill_row_without_outliers(hanging, int(i), parameters, hold, row, fold);
      const double scale = (1 - outlier) * weight;
      for (size_t j = 0; j < next.size(); ++j) next[j] += scale * row[j];
    }
    // The outlier part of every row is the same uniform row: Σ_i w_i · ε_t / N.
    const double uniform = outlier * total_weight / double(next.size());
    for (size_t j = 0; j < next.size(); ++j) log_p[j] = largest + std::log(next[j] + uniform);
  }
  // Mass is conserved row by row; this only removes rounding.
  (void)belief.normalise();
}

namespace {

// An unnormalised row of weights w_j (at least two) as the probabilities of the second grasp
// taking j while `held` is held: (1 − ε)·w_j / Σ_{k≠held} w_k + ε/(N − 1) for j ≠ held, 0 for
// held; uniform over the others when none of them has weight (every other vertex far from the
// grasp: all outlier).
void to_second_grasp_probabilities(std::vector<double>& row, int held, double outlier) {
  row[size_t(held)] = 0;
  const double sum = std::accumulate(row.begin(), row.end(), 0.0);
  const double others = double(row.size() - 1);
  for (size_t j = 0; j < row.size(); ++j) {
    if (int(j) == held) continue;
    row[j] = sum > 0 ? (1 - outlier) * row[j] / sum + outlier / others : 1.0 / others;
  }
}

// P(a, i, j) = P(a, i) · row_i(j) for the rows `fill_row(hanging, i, row)` writes (unnormalised,
// any j = i entry ignored), each mixed with the uniform outlier part over the N − 1 others.
template <typename FillRow>
Belief second_grasp_from_rows(const Belief& belief, std::span<const CandidateArticle> candidates,
                              const EstimatorParameters& parameters, Gripper holding,
                              const char* caller, FillRow fill_row) {
  detail::check_one_gripper_belief(belief, candidates, caller);
  std::vector<std::vector<GraspState>> pairs(size_t(belief.article_count()));
  std::vector<std::vector<double>> log_p(pairs.size());
  std::vector<double> row;
  for (int a = 0; a < belief.article_count(); ++a) {
    const auto& hanging = candidates[a].hanging;
    const std::span<const double> held = belief.log_probabilities(a);
    for (int i = 0; i < int(held.size()); ++i) {
      if (held[i] == -std::numeric_limits<double>::infinity()) continue;
      fill_row(hanging, i, row);
      // A one-vertex mesh has no second vertex to grasp; make_candidate allows it, the pair
      // phase cannot use it.
      if (row.size() < 2) continue;
      to_second_grasp_probabilities(row, i, parameters.lowest_point_outlier_fraction);
      for (int j = 0; j < int(row.size()); ++j) {
        const double p = row[size_t(j)];
        if (j == i || p == 0) continue;
        pairs[a].push_back(holding == Gripper::left ? GraspState{i, j} : GraspState{j, i});
        log_p[a].push_back(held[i] + std::log(p));
      }
    }
  }
  auto next = Belief::two_grippers(std::move(pairs), std::move(log_p));
  // Only a belief without any mass fails, and check_one_gripper_belief's input is normalised.
  if (!next) throw std::logic_error(cat(caller, ": ", next.error().message));
  next->prune_by_mass();
  return std::move(next).value();
}

void check_grasp(const BelowHolderGrasp& grasp) {
  if (!(grasp.depth_m > 0) || !(grasp.edge_sigma_m > 0) || !(grasp.max_depth_ratio >= 1)) {
    throw std::invalid_argument(cat("below-holder grasp: depth ", grasp.depth_m, " m, ratio ",
                                    grasp.max_depth_ratio, ", edge sigma ", grasp.edge_sigma_m,
                                    " m (need depth > 0, ratio >= 1, sigma > 0)"));
  }
}

// Unnormalised: 1 inside [depth, ratio·depth], a Gaussian fall-off outside.
void fill_below_holder_row(const sim::HangingTable& hanging, int held,
                           const BelowHolderGrasp& grasp, std::vector<double>& row) {
  const int n = hanging.vertex_count;
  const double low = grasp.depth_m, high = grasp.max_depth_ratio * grasp.depth_m;
  row.resize(size_t(n));
  for (int j = 0; j < n; ++j) {
    const double d = hanging.depth(held, j);
    const double outside = d < low ? low - d : d > high ? d - high : 0.0;
    row[size_t(j)] = std::exp(-0.5 * std::pow(outside / grasp.edge_sigma_m, 2));
  }
}

}  // namespace

Belief second_grasp_transition(const Belief& belief, std::span<const CandidateArticle> candidates,
                               const EstimatorParameters& parameters, Gripper holding,
                               const HangingHold& hold) {
  std::vector<double> fold;
  return second_grasp_from_rows(
      belief, candidates, parameters, holding, "second_grasp_transition",
      [&](const sim::HangingTable& hanging, int i, std::vector<double>& row) {
        fill_row_without_outliers(hanging, i, parameters, hold, row, fold);
      });
}

std::vector<double> second_grasp_row(const sim::HangingTable& hanging, int held,
                                     const EstimatorParameters& parameters,
                                     const HangingHold& hold) {
  check_held(hanging, held, "second_grasp_row");
  std::vector<double> row, fold;
  fill_row_without_outliers(hanging, held, parameters, hold, row, fold);
  if (row.size() < 2) {
    row[size_t(held)] = 0;
    return row;
  }
  to_second_grasp_probabilities(row, held, parameters.lowest_point_outlier_fraction);
  return row;
}

std::vector<double> below_holder_row(const sim::HangingTable& hanging, int held,
                                     const BelowHolderGrasp& grasp, double outlier_fraction) {
  check_held(hanging, held, "below_holder_row");
  check_grasp(grasp);
  std::vector<double> row;
  fill_below_holder_row(hanging, held, grasp, row);
  if (row.size() < 2) {
    row[size_t(held)] = 0;
    return row;
  }
  to_second_grasp_probabilities(row, held, outlier_fraction);
  return row;
}

Belief below_holder_transition(const Belief& belief, std::span<const CandidateArticle> candidates,
                               const EstimatorParameters& parameters, Gripper holding,
                               const BelowHolderGrasp& grasp) {
  check_grasp(grasp);
  return second_grasp_from_rows(
      belief, candidates, parameters, holding, "below_holder_transition",
      [&](const sim::HangingTable& hanging, int i, std::vector<double>& row) {
        fill_below_holder_row(hanging, i, grasp, row);
      });
}

Belief release_transition(const Belief& belief, std::span<const CandidateArticle> candidates,
                          Gripper released) {
  if (belief.phase() != GraspPhase::two_grippers ||
      belief.article_count() != int(candidates.size())) {
    throw std::invalid_argument(cat("release_transition: needs a two-gripper belief over the ",
                                    candidates.size(), " candidates"));
  }
  std::vector<int> counts;
  for (const auto& candidate : candidates) counts.push_back(candidate.vertex_count());
  Belief next = Belief::uniform_one_gripper(counts);
  for (int a = 0; a < belief.article_count(); ++a) {
    std::vector<double> mass(size_t(counts[size_t(a)]), 0.0);
    for (int s = 0; s < belief.state_count(a); ++s) {
      const GraspState g = belief.grasp_state(a, s);
      const int kept = released == Gripper::right ? g.first_vertex : g.second_vertex;
      mass.at(size_t(kept)) += belief.probability(a, s);
    }
    const std::span<double> log_p = next.log_probabilities(a);
    for (size_t i = 0; i < mass.size(); ++i) {
      log_p[i] = mass[i] > 0 ? std::log(mass[i]) : -std::numeric_limits<double>::infinity();
    }
  }
  // The marginals sum to the belief's mass, 1: normalising only removes rounding.
  if (auto normalised = next.normalise(); !normalised) {
    throw std::logic_error(cat("release_transition: ", normalised.error().message));
  }
  return next;
}

}  // namespace unfurl::estimate
