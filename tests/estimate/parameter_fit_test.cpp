// The fits recover known parameters from samples drawn from the model itself: a test of the
// maximum-likelihood arithmetic. (The real fit uses world observations: unfurl-fit.)
#include "unfurl/estimate/parameter_fit.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace unfurl::estimate
