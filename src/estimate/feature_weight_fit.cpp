#include "unfurl/estimate/feature_weight_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "unfurl/align/dtw.hpp"

namespace unfurl::estimate {

namespace {

constexpr double kNoMass = -std::numeric_limits<double>::infinity();

double median_right_cost(const std::vector<LabelledView>& views) {
  std::vector<double> costs;
  for (const LabelledView& view : views) {
    for (size_t k = 0; k < view.cost.size(); ++k) {
      if (view.correct[k]) costs.push_back(view.cost[k]);
    }
  }
  if (costs.empty()) return 0;
  std::nth_element(costs.begin(), costs.begin() + costs.size() / 2, costs.end());
  return costs[costs.size() / 2];
}

}  // namespace

std::vector<int> choose_states_to_keep(std::span<const double> log_prior,
                                       std::span<const char> correct, double mass_fraction,
                                       size_t max_states) {
  if (log_prior.size() != correct.size()) {
    throw std::invalid_argument("choose_states_to_keep: the lists differ in size");
  }
  std::vector<int> order(log_prior.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return log_prior[size_t(a)] > log_prior[size_t(b)]; });
  const double top = order.empty() ? 0 : log_prior[size_t(order.front())];
  double total = 0;
  for (double lp : log_prior) total += std::exp(lp - top);
  std::vector<char> keep(log_prior.size(), 0);
  for (size_t k = 0; k < correct.size(); ++k) keep[k] = correct[k];
  double held = 0;
  size_t kept = 0;
  for (int index : order) {
    if (kept >= max_states || held >= mass_fraction * total) break;
    keep[size_t(index)] = 1;
    held += std::exp(log_prior[size_t(index)] - top);
    ++kept;
  }
  std::vector<int> indices;
  for (size_t k = 0; k < keep.size(); ++k) {
    if (keep[k]) indices.push_back(int(k));
  }
  return indices;
}

LabelledView rescore_kept_states(const LabelledView& view, const align::FeatureWeights& weights,
                                 int dtw_band, ThreadPool& pool) {
  if (view.observed_px.empty()) {
    throw std::invalid_argument("rescore_kept_states: the view has no observed contour");
  }
  if (view.kept.size() != view.kept_predicted_px.size()) {
    throw std::invalid_argument("rescore_kept_states: kept states and their contours differ");
  }
  std::vector<char> is_kept(view.log_prior.size(), 0);
  for (int index : view.kept) {
    if (index < 0 || size_t(index) >= view.log_prior.size() || is_kept[size_t(index)]) {
      throw std::invalid_argument("rescore_kept_states: a kept index is out of range or repeated");
    }
    is_kept[size_t(index)] = 1;
  }
  const align::ContourFeatures observed = align::compute_features(view.observed_px, weights);
  align::DtwOptions options;
  options.band = dtw_band;
  std::vector<double> costs(view.kept.size(), -1);
  std::vector<align::DtwWorkspace> workspaces(pool.size());
  pool.parallel_for(view.kept.size(), [&](size_t i, size_t worker) {
    const vision::Contour& predicted = view.kept_predicted_px[i];
    if (predicted.empty()) return;
    costs[i] = align::dtw_cost(align::compute_features(predicted, weights), observed, options,
                               &workspaces[worker]);
  });
  const double worst = std::max(0.0, *std::max_element(costs.begin(), costs.end()));
  LabelledView scored;
  double rest_top = kNoMass;
  for (size_t k = 0; k < view.log_prior.size(); ++k) {
    if (!is_kept[k]) rest_top = std::max(rest_top, view.log_prior[k]);
  }
  for (size_t i = 0; i < view.kept.size(); ++i) {
    const size_t k = size_t(view.kept[i]);
    scored.log_prior.push_back(view.log_prior[k]);
    scored.cost.push_back(costs[i] < 0 ? worst : costs[i]);
    scored.correct.push_back(view.correct[k]);
  }
  if (rest_top > kNoMass) {
    double rest = 0;
    for (size_t k = 0; k < view.log_prior.size(); ++k) {
      if (!is_kept[k]) rest += std::exp(view.log_prior[k] - rest_top);
    }
    scored.log_prior.push_back(rest_top + std::log(rest));
    scored.cost.push_back(worst);
    scored.correct.push_back(0);
  }
  return scored;
}

FeatureWeightFit fit_feature_weights(std::span<const LabelledView> views,
                                     const align::FeatureWeights& start, double start_uniform_cost,
                                     double start_decay_per_cost, int dtw_band, ThreadPool& pool,
                                     const WeightFitProgress& progress) {
  std::vector<const LabelledView*> usable;
  for (const LabelledView& view : views) {
    if (!view.observed_px.empty() && !view.kept.empty()) usable.push_back(&view);
  }
  if (usable.empty()) {
    throw std::invalid_argument("fit_feature_weights: no view has kept contours");
  }
  constexpr std::array<double, 7> kGridFirst{0, 2.5, 5, 10, 20, 40, 80};
  constexpr std::array<double, 7> kGridSecond{0, 12.5, 25, 50, 100, 200, 400};
  constexpr int kRefineRounds = 12;
  const size_t total = 1 + kGridFirst.size() * kGridSecond.size() + 4 * kRefineRounds;
  size_t done = 0;

  std::vector<LabelledView> scored(usable.size());
  const auto score_at = [&](const align::FeatureWeights& weights) {
    for (size_t v = 0; v < usable.size(); ++v) {
      scored[v] = rescore_kept_states(*usable[v], weights, dtw_band, pool);
    }
  };
  score_at(start);
  FeatureWeightFit fit;
  fit.weights = start;
  fit.start = fit_contour_density_for_decisions(scored, start_uniform_cost, start_decay_per_cost);
  fit.density = fit.start;
  const double start_median = median_right_cost(scored);
  fit.settings = 1;
  if (progress) progress(++done, total);

  const auto consider = [&](double first, double second) {
    if (first < 0 || second < 0) return false;
    align::FeatureWeights weights = start;
    weights.first_derivative = first;
    weights.second_derivative = second;
    if (first == fit.weights.first_derivative && second == fit.weights.second_derivative) {
      return false;
    }
    score_at(weights);
    const double median = median_right_cost(scored);
    const double scale = start_median > 0 && median > 0 ? median / start_median : 1.0;
    const DecisionContourFit density = fit_contour_density_for_decisions(
        scored, start_uniform_cost * scale, start_decay_per_cost / scale);
    ++fit.settings;
    if (progress) progress(++done, total);
    if (!(density.log_likelihood > fit.density.log_likelihood)) return false;
    fit.weights = weights;
    fit.density = density;
    return true;
  };
  for (double first : kGridFirst) {
    for (double second : kGridSecond) consider(first, second);
  }
  // From the grid's best, by a factor shrinking from 2; a weight at 0 steps to the grid's
  // smallest non-zero value instead.
  double factor = 2;
  for (int round = 0; round < kRefineRounds && factor > std::pow(2.0, 1.0 / 8) * 0.999; ++round) {
    const double first = fit.weights.first_derivative, second = fit.weights.second_derivative;
    const double first_up = first > 0 ? first * factor : kGridFirst[1];
    const double second_up = second > 0 ? second * factor : kGridSecond[1];
    const bool moved = consider(first_up, second) || consider(first / factor, second) ||
                       consider(first, second_up) || consider(first, second / factor);
    if (!moved) factor = std::sqrt(factor);
  }
  if (progress) progress(total, total);
  return fit;
}

}  // namespace unfurl::estimate
