// The feature-weight fit on drawn views whose right answer differs from the wrong ones in shape,
// not in place: the fit must find that the derivative terms tell them apart.
#include "unfurl/estimate/feature_weight_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "unfurl/align/dtw.hpp"

namespace unfurl::estimate {
namespace {

// `m` points uniformly in arc length along the polyline.
vision::Contour resample(const std::vector<Eigen::Vector2d>& polyline, int m) {
  std::vector<double> at{0};
  for (size_t i = 1; i < polyline.size(); ++i) {
    at.push_back(at.back() + (polyline[i] - polyline[i - 1]).norm());
  }
  vision::Contour out;
  size_t segment = 1;
  for (int k = 0; k < m; ++k) {
    const double s = at.back() * k / (m - 1);
    while (segment + 1 < polyline.size() && at[segment] < s) ++segment;
    const double t = (s - at[segment - 1]) / (at[segment] - at[segment - 1]);
    out.push_back(polyline[segment - 1] + t * (polyline[segment] - polyline[segment - 1]));
  }
  return out;
}

// A hanging outline from the left gripper (−w/2, 0) down, along the bottom and up to the right
// one; with a notch (a downward spike 25 px deep, 40 px wide) in the bottom edge centred at
// `notch_x`, when given.
vision::Contour hanging_outline(double width, std::optional<double> notch_x, std::mt19937& rng) {
  const double height = 250;
  std::vector<Eigen::Vector2d> polyline{{-width / 2, 0}, {-width / 2, height}};
  if (notch_x) {
    polyline.emplace_back(*notch_x - 20, height);
    polyline.emplace_back(*notch_x, height + 25);
    polyline.emplace_back(*notch_x + 20, height);
  }
  polyline.emplace_back(width / 2, height);
  polyline.emplace_back(width / 2, 0);
  auto contour = resample(polyline, 80);
  std::normal_distribution<double> jitter(0, 0.3);
  for (auto& p : contour) p += Eigen::Vector2d(jitter(rng), jitter(rng));
  return contour;
}

// Each view: observed, a notched outline; its right state the same notch on an outline 4–8%
// wider (a placement error everywhere), the wrong ones at the observed width without the notch
// or with it on the other side. By position alone a wrong one is nearer.
std::vector<LabelledView> drawn_views(std::mt19937& rng) {
  std::uniform_real_distribution<double> wider(1.04, 1.08);
  std::vector<LabelledView> views(12);
  for (LabelledView& view : views) {
    view.observed_px = hanging_outline(200, 40.0, rng);
    for (int k = 0; k < 12; ++k) {
      const bool right = k == 0;
      const double scale = wider(rng);
      view.log_prior.push_back(0);
      view.correct.push_back(right);
      view.cost.push_back(0);  // not read by the weight fit
      view.kept.push_back(k);
      view.kept_predicted_px.push_back(right   ? hanging_outline(200 * scale, 40 * scale, rng)
                                       : k % 2 ? hanging_outline(200, std::nullopt, rng)
                                               : hanging_outline(200, -40.0, rng));
    }
  }
  return views;
}

TEST(FitFeatureWeights, FindsTheShapeTermsWhenPositionAloneMisleads) {
  std::mt19937 rng(11);
  const auto views = drawn_views(rng);
  ThreadPool pool(2);
  const align::FeatureWeights position_only{1, 0, 0};
  const auto fit = fit_feature_weights(views, position_only, 0, 1e-2, -1, pool);
  EXPECT_LE(fit.start.right_decisions, 2u);  // the premise: position alone picks wrong ones
  EXPECT_GE(fit.density.right_decisions, 11u);
  EXPECT_GT(fit.density.log_likelihood, fit.start.log_likelihood + 10);
  EXPECT_GT(fit.weights.first_derivative + fit.weights.second_derivative, 0);
  EXPECT_EQ(fit.weights.position, 1);
  EXPECT_GT(fit.settings, 49u);
  // What it reports is the decision fit at its weights.
  std::vector<LabelledView> rescored;
  for (const auto& view : views)
    rescored.push_back(rescore_kept_states(view, fit.weights, -1, pool));
  const auto again = fit_contour_density_for_decisions(rescored, fit.density.uniform_cost,
                                                       fit.density.decay_per_cost);
  EXPECT_NEAR(again.start_log_likelihood, fit.density.log_likelihood, 1e-9);
}

TEST(RescoreKeptStates, GivesTheDtwCostsAndLumpsTheRestAtTheWorstKeptCost) {
  std::mt19937 rng(12);
  LabelledView view;
  view.observed_px = hanging_outline(200, 40.0, rng);
  view.log_prior = {std::log(0.5), std::log(0.2), std::log(0.2), std::log(0.1)};
  view.correct = {0, 1, 0, 0};
  view.cost = {0, 0, 0, 0};
  view.kept = {0, 1, 3};
  view.kept_predicted_px = {
      hanging_outline(200, std::nullopt, rng), hanging_outline(210, 42.0, rng), {}};
  ThreadPool pool(2);
  const align::FeatureWeights weights{1, 10, 50};
  const LabelledView scored = rescore_kept_states(view, weights, -1, pool);
  ASSERT_EQ(scored.cost.size(), 4u);  // three kept, one lumped
  const auto observed = align::compute_features(view.observed_px, weights);
  const double first =
      align::dtw_cost(align::compute_features(view.kept_predicted_px[0], weights), observed, {});
  const double second =
      align::dtw_cost(align::compute_features(view.kept_predicted_px[1], weights), observed, {});
  EXPECT_DOUBLE_EQ(scored.cost[0], first);
  EXPECT_DOUBLE_EQ(scored.cost[1], second);
  EXPECT_DOUBLE_EQ(scored.cost[2], std::max(first, second));  // unscored: the worst kept
  EXPECT_DOUBLE_EQ(scored.cost[3], std::max(first, second));  // the rest
  EXPECT_EQ(scored.correct, (std::vector<char>{0, 1, 0, 0}));
  EXPECT_NEAR(scored.log_prior[2], std::log(0.1), 1e-12);
  EXPECT_NEAR(scored.log_prior[3], std::log(0.2), 1e-12);  // state 2, left out

  LabelledView bad = view;
  bad.kept = {0, 1, 4};
  EXPECT_THROW(rescore_kept_states(bad, weights, -1, pool), std::invalid_argument);
  bad = view;
  bad.kept_predicted_px.pop_back();
  EXPECT_THROW(rescore_kept_states(bad, weights, -1, pool), std::invalid_argument);
  bad = view;
  bad.observed_px.clear();
  EXPECT_THROW(rescore_kept_states(bad, weights, -1, pool), std::invalid_argument);
  EXPECT_THROW(fit_feature_weights(std::vector{LabelledView{}}, weights, 0, 1e-3, -1, pool),
               std::invalid_argument);
}

TEST(ChooseStatesToKeep, TheRightOnesAndTheLikeliestUpToTheMassOrTheCap) {
  const std::vector<double> log_prior{std::log(0.15), std::log(0.5), std::log(0.05), std::log(0.3)};
  const std::vector<char> correct{0, 0, 1, 0};
  EXPECT_EQ(choose_states_to_keep(log_prior, correct, 0.75, 10), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(choose_states_to_keep(log_prior, correct, 0.81, 10), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(choose_states_to_keep(log_prior, correct, 0.99, 1), (std::vector<int>{1, 2}));
  EXPECT_THROW(choose_states_to_keep(log_prior, std::vector<char>{0, 1}, 0.9, 10),
               std::invalid_argument);
}

}  // namespace
}  // namespace unfurl::estimate
