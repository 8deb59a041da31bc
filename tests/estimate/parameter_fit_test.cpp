// The fits recover known parameters from samples drawn from the model itself: a test of the
// maximum-likelihood arithmetic. (The real fit uses world observations: unfurl-fit.)
#include "unfurl/estimate/parameter_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "test_articles.hpp"
#include "unfurl/estimate/contour_likelihood.hpp"
#include "unfurl/estimate/transition.hpp"

namespace unfurl::estimate {
namespace {

TEST(FitLambda, RecoversTheSoftmaxSharpnessFromDrawnTransitions) {
  const auto& towels = testing::towels();
  std::mt19937 rng(11);
  for (const double truth : {30.0, 150.0}) {
    std::vector<LabelledTransition> samples;
    for (int k = 0; k < 400; ++k) {
      const int article = k % 3;
      const int held =
          std::uniform_int_distribution<int>(0, towels[article].vertex_count() - 1)(rng);
      const auto row = lowest_point_row(towels[article].hanging, held, truth);
      const int grasped = std::discrete_distribution<int>(row.begin(), row.end())(rng);
      if (grasped == held) continue;
      samples.push_back({article, held, grasped, false});
    }
    const auto fit = fit_lambda(samples, towels);
    EXPECT_NEAR(fit.lambda_per_m, truth, 0.2 * truth);
    EXPECT_EQ(fit.samples, samples.size());
  }
  const std::vector<LabelledTransition> bad{{0, 0, 0, true}};
  EXPECT_THROW(fit_lambda(bad, towels), std::invalid_argument);
}

TEST(FitLambda, WithOutliersRecoversTheSharpnessAndTheUniformFraction) {
  const auto& towels = testing::towels();
  std::mt19937 rng(12);
  const double truth = 150, outlier = 0.15;
  std::vector<LabelledTransition> samples;
  for (int k = 0; k < 1500; ++k) {
    const int article = k % 3;
    const int held = std::uniform_int_distribution<int>(0, towels[article].vertex_count() - 1)(rng);
    const auto row = lowest_point_row(towels[article].hanging, held, truth, outlier);
    const int grasped = std::discrete_distribution<int>(row.begin(), row.end())(rng);
    samples.push_back({article, held, grasped, false});
  }
  const auto fit = fit_lambda(samples, towels, true);
  EXPECT_NEAR(fit.lambda_per_m, truth, 0.2 * truth);
  EXPECT_NEAR(fit.outlier_fraction, outlier, 0.04);
  // The paper's model fitted to the same grasps is far flatter: the outliers pull λ down.
  EXPECT_LT(fit_lambda(samples, towels).lambda_per_m, 0.5 * truth);
  EXPECT_GT(fit.log_likelihood, fit_lambda(samples, towels).log_likelihood);
}

TEST(FitLambdaWithFold, RecoversTheShortfallFromHoldsThatReadShort) {
  const auto& towels = testing::towels();
  std::mt19937 rng(13);
  EstimatorParameters truth;
  truth.lambda_per_m = 150;
  truth.lowest_point_outlier_fraction = 0.05;
  truth.mu_m = -0.02;
  truth.sigma_h_m = 0.01;
  truth.fold_shortfall_m = 0.1;
  truth.fold_softness_m = 0.02;
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> noise(0, truth.sigma_h_m);
  std::vector<LabelledTransition> samples;
  for (int k = 0; k < 1500; ++k) {
    const int article = k % 3;
    const auto& hanging = towels[article].hanging;
    const int held = std::uniform_int_distribution<int>(0, towels[article].vertex_count() - 1)(rng);
    // Half the holds read as simulated, half up to 60% short; some have no height.
    const double simulated_m = hanging.height_m[size_t(held)];
    double height_m = simulated_m + truth.mu_m + noise(rng);
    if (k % 2) height_m -= 0.6 * simulated_m * unit(rng);
    const std::optional<double> hold =
        k % 7 == 0 ? std::nullopt : std::optional(std::max(0.01, height_m));
    const bool kept = k % 3 == 1;
    const auto row = kept ? second_grasp_row(hanging, held, truth, {hold})
                          : lowest_point_row(hanging, held, truth, {hold});
    const int grasped = std::discrete_distribution<int>(row.begin(), row.end())(rng);
    if (kept && grasped == held) continue;
    samples.push_back({article, held, grasped, kept, hold.value_or(NAN)});
  }
  const auto fit = fit_lambda_with_fold(samples, towels, truth);
  EXPECT_NEAR(fit.shortfall_m, truth.fold_shortfall_m, 0.04);
  EXPECT_NEAR(fit.lambda.lambda_per_m, truth.lambda_per_m, 0.25 * truth.lambda_per_m);
  EXPECT_NEAR(fit.lambda.outlier_fraction, truth.lowest_point_outlier_fraction, 0.04);
  EXPECT_GT(fit.lambda.log_likelihood, fit.without_fold.log_likelihood + 10);
  // The likelihood maximised is the estimator's: Σ log of its rows at the fitted parameters.
  EstimatorParameters fitted = truth;
  fitted.lambda_per_m = fit.lambda.lambda_per_m;
  fitted.lowest_point_outlier_fraction = fit.lambda.outlier_fraction;
  fitted.fold_shortfall_m = fit.shortfall_m;
  fitted.fold_softness_m = fit.softness_m;
  double log_likelihood = 0;
  for (const auto& s : samples) {
    const auto& hanging = towels[s.article].hanging;
    const auto hold =
        std::isfinite(s.hold_height_m) ? std::optional(s.hold_height_m) : std::nullopt;
    const auto row = s.held_kept ? second_grasp_row(hanging, s.held, fitted, {hold})
                                 : lowest_point_row(hanging, s.held, fitted, {hold});
    log_likelihood += std::log(row[size_t(s.grasped)]);
  }
  EXPECT_NEAR(fit.lambda.log_likelihood, log_likelihood, 1e-6 * std::abs(log_likelihood));
}

TEST(FitLambda, CountsEachDepthAsAtMostTheFloorBelowTheHold) {
  const auto& towels = testing::towels();
  std::mt19937 rng(17);
  EstimatorParameters truth;
  truth.lambda_per_m = 120;
  truth.lowest_point_outlier_fraction = 0.05;
  std::vector<LabelledTransition> samples;
  for (int k = 0; k < 1200; ++k) {
    const int article = k % 3;
    const auto& hanging = towels[article].hanging;
    const int held = std::uniform_int_distribution<int>(0, towels[article].vertex_count() - 1)(rng);
    // Every other hold is lifted to only 70% of its simulated hang: its deep end lies on the floor.
    const double floor_m = k % 2 ? 0.7 * hanging.height_m[size_t(held)] : HUGE_VAL;
    const bool kept = k % 3 == 1;
    const HangingHold hold{std::nullopt, floor_m};
    const auto row = kept ? second_grasp_row(hanging, held, truth, hold)
                          : lowest_point_row(hanging, held, truth, hold);
    const int grasped = std::discrete_distribution<int>(row.begin(), row.end())(rng);
    if (kept && grasped == held) continue;
    samples.push_back({article, held, grasped, kept, NAN, floor_m});
  }
  const auto fit = fit_lambda(samples, towels, true);
  EXPECT_NEAR(fit.lambda_per_m, truth.lambda_per_m, 0.2 * truth.lambda_per_m);
  EXPECT_NEAR(fit.outlier_fraction, truth.lowest_point_outlier_fraction, 0.03);
  // Fitted as if there were no floor, the floored holds' grasps look like outliers.
  std::vector<LabelledTransition> no_floor = samples;
  for (auto& s : no_floor) s.floor_below_m = HUGE_VAL;
  EXPECT_GT(fit.log_likelihood, fit_lambda(no_floor, towels, true).log_likelihood + 10);
  // The likelihood maximised is the estimator's rows', with and without the fold fit (no heights
  // here, so the fold part stays off).
  const auto folded = fit_lambda_with_fold(samples, towels, truth);
  EXPECT_NEAR(folded.lambda.log_likelihood, fit.log_likelihood,
              1e-6 * std::abs(fit.log_likelihood));
  EstimatorParameters fitted = truth;
  fitted.lambda_per_m = fit.lambda_per_m;
  fitted.lowest_point_outlier_fraction = fit.outlier_fraction;
  double log_likelihood = 0;
  for (const auto& s : samples) {
    const auto& hanging = towels[s.article].hanging;
    const HangingHold hold{std::nullopt, s.floor_below_m};
    const auto row = s.held_kept ? second_grasp_row(hanging, s.held, fitted, hold)
                                 : lowest_point_row(hanging, s.held, fitted, hold);
    log_likelihood += std::log(row[size_t(s.grasped)]);
  }
  EXPECT_NEAR(fit.log_likelihood, log_likelihood, 1e-6 * std::abs(log_likelihood));
}

TEST(FitGaussian, WithOutliersFindsTheCoreAndTheFraction) {
  std::mt19937 rng(3);
  std::normal_distribution<double> core(-0.02, 0.04);
  std::uniform_real_distribution<double> anywhere(-1.0, 1.0);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<double> residuals;
  for (int k = 0; k < 3000; ++k) residuals.push_back(unit(rng) < 0.12 ? anywhere(rng) : core(rng));
  const auto fit = fit_gaussian_with_outliers(residuals, 0.005, 2.0);
  EXPECT_NEAR(fit.mean, -0.02, 0.005);
  EXPECT_NEAR(fit.sigma, 0.04, 0.005);
  EXPECT_NEAR(fit.outlier_fraction, 0.12, 0.03);
  // One Gaussian for all of them is several times wider.
  EXPECT_GT(fit_gaussian(residuals, 0.005).sigma, 3 * 0.04);
  EXPECT_THROW(fit_gaussian_with_outliers(std::vector<double>{0.1}, 0.005, 2.0),
               std::invalid_argument);
}

TEST(FitHeightMixture, FindsTheCoreTheWidePartAndTheUniformFraction) {
  std::mt19937 rng(5);
  std::normal_distribution<double> core(-0.01, 0.04), wide(-0.01, 0.22);
  std::uniform_real_distribution<double> anywhere(-1.0, 1.0);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<double> residuals;
  for (int k = 0; k < 6000; ++k) {
    const double u = unit(rng);
    residuals.push_back(u < 0.05 ? anywhere(rng) : u < 0.40 ? wide(rng) : core(rng));
  }
  const auto fit = fit_height_mixture(residuals, 0.005, 2.0);
  EXPECT_NEAR(fit.mean, -0.01, 0.005);
  EXPECT_NEAR(fit.sigma, 0.04, 0.005);
  EXPECT_NEAR(fit.wide_sigma, 0.22, 0.03);
  EXPECT_NEAR(fit.wide_fraction, 0.35, 0.05);
  EXPECT_NEAR(fit.outlier_fraction, 0.05, 0.03);
  // Better than the core and the uniform part alone, which widen the core or call the wide part
  // outliers.
  const auto without = fit_gaussian_with_outliers(residuals, 0.005, 2.0);
  EXPECT_GT(fit.log_likelihood, without.log_likelihood + 50);
  EXPECT_THROW(fit_height_mixture(std::vector<double>{0.1, 0.2}, 0.005, 2.0),
               std::invalid_argument);
}

TEST(FitHeightMixture, OnAFewDrawsIsNoWorseThanWithoutTheWidePart) {
  // 81 residuals as the world gives them: a sharp core, a wide part of half the mass, a few
  // outliers. The mixture nests the core-and-outliers model (w = 0), so its fit can only be as
  // likely or more; one EM start stopped below it.
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> part(0, 1), anywhere(-1, 1);
    std::normal_distribution<double> core(-0.01, 0.03), wide(-0.01, 0.17);
    std::vector<double> residuals;
    for (int k = 0; k < 81; ++k) {
      const double u = part(rng);
      residuals.push_back(u < 0.03 ? anywhere(rng) : u < 0.58 ? wide(rng) : core(rng));
    }
    const auto mixture = fit_height_mixture(residuals, 0.005, 2.0);
    const auto without = fit_gaussian_with_outliers(residuals, 0.005, 2.0);
    EXPECT_GE(mixture.log_likelihood, without.log_likelihood - 1e-6) << "seed " << seed;
    EXPECT_LT(mixture.sigma, mixture.wide_sigma);
  }
}

TEST(FitGaussian, IsTheSampleMeanAndMlSpreadWithAFloor) {
  const std::vector<double> residuals{0.01, 0.03, 0.02, 0.00};
  const auto fit = fit_gaussian(residuals, 0.001);
  EXPECT_NEAR(fit.mean, 0.015, 1e-12);
  EXPECT_NEAR(fit.sigma, std::sqrt(0.000125), 1e-12);
  // At the ML fit, Σ z² = n: log L = −n/2 · (1 + log 2πσ²).
  EXPECT_NEAR(fit.log_likelihood, -2 * (1 + std::log(2 * std::numbers::pi * 0.000125)), 1e-9);
  EXPECT_NEAR(fit_gaussian(std::vector<double>{0.02, 0.02}, 0.005).sigma, 0.005, 1e-15);
}

TEST(FitContourDensity, RecoversFAndDFromDrawnCosts) {
  EstimatorParameters truth;
  truth.contour_uniform_cost = 300;
  truth.contour_decay_per_cost = 0.01;
  // Inverse-CDF draws: mass f/(f + 1/d) uniform on [0, f), the rest f + Exp(d).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  const double uniform_mass = 300 / (300 + 100.0);
  std::vector<double> costs;
  for (int k = 0; k < 4000; ++k) {
    const double x = u(rng);
    costs.push_back(x < uniform_mass
                        ? 300 * x / uniform_mass
                        : 300 - std::log(1 - (x - uniform_mass) / (1 - uniform_mass)) / 0.01);
  }
  const auto fit = fit_contour_density(costs);
  EXPECT_NEAR(fit.uniform_cost, 300, 15);
  EXPECT_NEAR(fit.decay_per_cost, 0.01, 0.001);
  // The fitted density is at least as likely as the truth on these samples.
  double truth_ll = 0;
  for (double c : costs) truth_ll += contour_log_likelihood(c, truth);
  EXPECT_GE(fit.log_likelihood, truth_ll - 1e-6);
  EXPECT_THROW(fit_contour_density(std::vector<double>{5.0, 5.0}), std::invalid_argument);
}

// Views of 200 states, one of them right: its cost drawn around `right_mean`, the wrong ones'
// uniformly in 3000 above `wrong_from`; `right_prior` nats more prior for the right state.
std::vector<LabelledView> drawn_views(std::mt19937& rng, double right_mean, double wrong_from,
                                      double right_prior) {
  std::normal_distribution<double> right_cost(right_mean, 300);
  std::uniform_real_distribution<double> wrong_cost(wrong_from, wrong_from + 3000);
  std::vector<LabelledView> views(30);
  for (LabelledView& view : views) {
    for (int k = 0; k < 200; ++k) {
      const bool right = k == 0;
      view.correct.push_back(right);
      view.cost.push_back(right ? std::max(0.0, right_cost(rng)) : wrong_cost(rng));
      view.log_prior.push_back(right ? right_prior : 0.0);
    }
  }
  return views;
}

// log P(right | view) under the estimator's own contour update: contour_log_likelihood with its
// normaliser, a log-sum-exp over the states.
double posterior_log_likelihood(const std::vector<LabelledView>& views, double f, double d) {
  EstimatorParameters parameters;
  parameters.contour_uniform_cost = f;
  parameters.contour_decay_per_cost = d;
  double total = 0;
  for (const LabelledView& view : views) {
    std::vector<double> log_p;
    for (size_t k = 0; k < view.cost.size(); ++k) {
      log_p.push_back(view.log_prior[k] + contour_log_likelihood(view.cost[k], parameters));
    }
    const double top = *std::max_element(log_p.begin(), log_p.end());
    double all = 0, right = 0;
    for (size_t k = 0; k < log_p.size(); ++k) {
      all += std::exp(log_p[k] - top);
      if (view.correct[k]) right += std::exp(log_p[k] - top);
    }
    total += std::log(right / all);
  }
  return total;
}

TEST(FitContourDensityForDecisions, SharpensTheDensityWhereTheRightStateCostsLess) {
  // Right states cost ~1000 ± 300, wrong ones 1100–4100: mostly, not always, more. The fit on
  // the right states' costs alone (the paper's) is flat up to most of them and so ties the right
  // state with every wrong one below its f.
  std::mt19937 rng(5);
  const auto views = drawn_views(rng, 1000, 1100, 0.0);
  std::vector<double> right_costs;
  for (const auto& view : views) right_costs.push_back(view.cost[0]);
  const auto density = fit_contour_density(right_costs);
  const auto fit =
      fit_contour_density_for_decisions(views, density.uniform_cost, density.decay_per_cost);
  EXPECT_EQ(fit.views, 30u);
  EXPECT_NEAR(fit.start_log_likelihood,
              posterior_log_likelihood(views, density.uniform_cost, density.decay_per_cost), 1e-6);
  EXPECT_GT(fit.log_likelihood, fit.start_log_likelihood + 10);
  EXPECT_GE(fit.right_decisions, fit.start_right_decisions);
  EXPECT_GE(fit.right_decisions, 15u);
  // What it reports is what the estimator's update gives (the normaliser cancels).
  EXPECT_NEAR(fit.log_likelihood,
              posterior_log_likelihood(views, fit.uniform_cost, fit.decay_per_cost), 1e-6);
  // Sharper than the flat start: a state 300 above the best loses more than a factor e.
  EXPECT_GT(fit.decay_per_cost * 300, 1.0);
}

TEST(FitContourDensityForDecisions, WhereTheCostsSayNothingTheContourCountsForLittle) {
  // Right and wrong states drawn from the same costs; the prior knows the right one (+3 nats):
  // a sharp density would only add noise, so the fit flattens it.
  std::mt19937 rng(6);
  auto views = drawn_views(rng, 0, 0, 3.0);
  std::uniform_real_distribution<double> cost(0, 3000);
  for (auto& view : views) view.cost[0] = cost(rng);
  const auto fit = fit_contour_density_for_decisions(views, 1500, 1e-3);
  const double prior_only = posterior_log_likelihood(views, 0, 1e-9);
  EXPECT_GT(fit.log_likelihood, prior_only - 1.0);
  EXPECT_LT(fit.decay_per_cost * 3000, 1.0);
}

LabelledView view_of(std::vector<double> log_prior, std::vector<double> cost,
                     std::vector<char> correct) {
  LabelledView view;
  view.log_prior = std::move(log_prior);
  view.cost = std::move(cost);
  view.correct = std::move(correct);
  return view;
}

TEST(FitContourDensityForDecisions, NeedsARightAndAWrongState) {
  const LabelledView all_wrong = view_of({0, 0}, {10, 20}, {0, 0});
  EXPECT_THROW(fit_contour_density_for_decisions(std::vector{all_wrong}, 10, 1e-3),
               std::invalid_argument);
  const LabelledView all_right = view_of({0, 0}, {10, 20}, {1, 1});
  EXPECT_THROW(fit_contour_density_for_decisions(std::vector{all_right}, 10, 1e-3),
               std::invalid_argument);
  const LabelledView ragged = view_of({0}, {10, 20}, {1, 0});
  EXPECT_THROW(fit_contour_density_for_decisions(std::vector{ragged}, 10, 1e-3),
               std::invalid_argument);
}

}  // namespace
}  // namespace unfurl::estimate
