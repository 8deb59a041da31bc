#include "unfurl/estimate/height_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "test_articles.hpp"

namespace unfurl::estimate {
namespace {

using testing::towels;

Belief uniform_over(const std::vector<CandidateArticle>& candidates) {
  std::vector<int> counts;
  for (const auto& c : candidates) counts.push_back(c.vertex_count());
  return Belief::uniform_one_gripper(counts);
}

float median_height(const CandidateArticle& article) {
  std::vector<float> heights = article.hanging.height_m;
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  return heights[heights.size() / 2];
}

TEST(HeightLikelihood, IsTheNormalDensityAroundTheSimulatedHeightPlusMu) {
  EstimatorParameters parameters;
  parameters.mu_m = 0.02;
  parameters.sigma_h_m = 0.05;
  const double peak = -std::log(0.05 * std::sqrt(2 * std::numbers::pi));
  EXPECT_NEAR(height_log_likelihood(0.72, 0.70, parameters), peak, 1e-12);
  EXPECT_NEAR(height_log_likelihood(0.77, 0.70, parameters), peak - 0.5, 1e-12);
  EXPECT_NEAR(height_log_likelihood(0.67, 0.70, parameters), peak - 0.5, 1e-12);
}

// μ 2 cm, σ_h 5 cm, ε_h 0.1 over H = 2 m.
EstimatorParameters with_outliers() {
  EstimatorParameters parameters;
  parameters.mu_m = 0.02;
  parameters.sigma_h_m = 0.05;
  parameters.height_outlier_fraction = 0.1;
  parameters.height_outlier_range_m = 2.0;
  return parameters;
}

TEST(HeightLikelihood, WithOutliersIsTheMixtureWithAUniformFloor) {
  EstimatorParameters parameters = with_outliers();
  const auto gaussian = [](double z) {
    return std::exp(-0.5 * z * z) / (0.05 * std::sqrt(2 * std::numbers::pi));
  };
  EXPECT_NEAR(height_log_likelihood(0.72, 0.70, parameters), std::log(0.9 * gaussian(0) + 0.05),
              1e-12);
  EXPECT_NEAR(height_log_likelihood(0.77, 0.70, parameters), std::log(0.9 * gaussian(1) + 0.05),
              1e-12);
  // A height 0.6 m short of the prediction (a garment hanging folded) costs log(ε/H), not 72 nats.
  EXPECT_NEAR(height_log_likelihood(0.12, 0.70, parameters), std::log(0.05), 1e-9);
  parameters.height_outlier_fraction = 1.0;
  Belief belief = uniform_over(towels());
  EXPECT_FALSE(apply_height_observation(belief, towels(), 0.5, parameters));
}

TEST(HeightLikelihood, WithAWidePartIsTheThreePartMixture) {
  EstimatorParameters parameters = with_outliers();
  parameters.height_wide_fraction = 0.3;
  parameters.height_wide_sigma_m = 0.2;
  const auto normal = [](double x, double sigma) {
    return std::exp(-0.5 * (x / sigma) * (x / sigma)) / (sigma * std::sqrt(2 * std::numbers::pi));
  };
  for (double observed : {0.72, 0.80, 1.00, 0.30}) {
    const double residual = observed - 0.70 - 0.02;
    EXPECT_NEAR(height_log_likelihood(observed, 0.70, parameters),
                std::log(0.6 * normal(residual, 0.05) + 0.3 * normal(residual, 0.2) + 0.05), 1e-12)
        << observed;
  }
  // A reading 0.3 m long (a long hang seen from above) costs far less than with the core alone.
  EstimatorParameters core_only = parameters;
  core_only.height_wide_fraction = 0;
  EXPECT_GT(
      height_log_likelihood(1.02, 0.70, parameters) - height_log_likelihood(1.02, 0.70, core_only),
      1.0);
  // The fractions must leave the core some mass.
  parameters.height_wide_fraction = 0.9;
  Belief belief = uniform_over(towels());
  const auto status = apply_height_observation(belief, towels(), 0.5, parameters);
  ASSERT_FALSE(status);
  EXPECT_NE(status.error().message.find("wide height part"), std::string::npos);
}

TEST(HeightObservation, TheSmallTowelsHeightMakesItTheMapArticle) {
  const auto& candidates = towels();  // [0] hand towel, [1] small, [2] large
  const EstimatorParameters parameters;
  for (int truth : {1, 0, 2}) {
    Belief belief = uniform_over(candidates);
    const double observed = median_height(candidates[truth]) + parameters.mu_m;
    ASSERT_TRUE(apply_height_observation(belief, candidates, observed, parameters));
    EXPECT_EQ(belief.map().article, truth) << candidates[truth].id;
    const auto marginal = belief.article_marginal();
    EXPECT_GT(marginal[truth], marginal[(truth + 1) % 3]) << candidates[truth].id;
    EXPECT_GT(marginal[truth], marginal[(truth + 2) % 3]) << candidates[truth].id;
    // Within the article, the mass moves to the states whose h_sim matches.
    const auto& heights = candidates[truth].hanging.height_m;
    for (int i = 0; i < candidates[truth].vertex_count(); ++i) {
      for (int j = 0; j < candidates[truth].vertex_count(); ++j) {
        if (std::abs(heights[i] - observed) < std::abs(heights[j] - observed)) {
          ASSERT_GT(belief.probability(truth, i), belief.probability(truth, j));
        }
      }
    }
  }
  // Held anywhere, the two larger towels hang longer than the small one's median height.
  Belief belief = uniform_over(candidates);
  ASSERT_TRUE(
      apply_height_observation(belief, candidates, median_height(candidates[1]), parameters));
  EXPECT_GT(belief.article_marginal()[1], 0.99);
}

TEST(HeightObservation, AHeightFarFromEveryStateStillLeavesAProperBelief) {
  const auto& candidates = towels();
  Belief belief = uniform_over(candidates);
  ASSERT_TRUE(apply_height_observation(belief, candidates, 25.0, EstimatorParameters{}));
  // Every likelihood underflows as a density; in log space the tallest hang still wins.
  double tallest = 0;
  int tallest_article = -1, tallest_vertex = -1;
  for (int a = 0; a < 3; ++a) {
    for (int i = 0; i < candidates[a].vertex_count(); ++i) {
      if (candidates[a].hanging.height_m[i] > tallest) {
        tallest = candidates[a].hanging.height_m[i], tallest_article = a, tallest_vertex = i;
      }
    }
  }
  EXPECT_EQ(belief.map().article, tallest_article);
  EXPECT_EQ(belief.map().state, tallest_vertex);
  double total = 0;
  for (double p : belief.article_marginal()) total += p;
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(HeightObservation, AGarmentTheSimulationHangsBelowTheFloorIsSeenLyingOnIt) {
  // Vertex 0 hangs the article 1.7 m, vertex 1 1.4 m, vertex 2 1.0 m; the gripper is 1.5 m up,
  // and the reading is the whole drop.
  const auto article = testing::hand_built({{0, 1.7f, 1.0f}, {1.4f, 0, 0.5f}, {1.0f, 0.5f, 0}});
  const std::vector<CandidateArticle> candidates{article};
  EstimatorParameters p;
  p.mu_m = -0.02;
  p.sigma_h_m = 0.04;
  const double observed_m = 1.48;
  Belief floored = uniform_over(candidates);
  ASSERT_TRUE(apply_height_observation(floored, candidates, observed_m, p, 1.5));
  const double on_floor = height_log_likelihood(observed_m, 1.5, p);
  const double short_of_it = height_log_likelihood(observed_m, double(1.4f), p);
  const double z = std::exp(on_floor) + std::exp(short_of_it) +
                   std::exp(height_log_likelihood(observed_m, double(1.0f), p));
  EXPECT_NEAR(floored.probability(0, 0), std::exp(on_floor) / z, 1e-12);
  EXPECT_NEAR(floored.probability(0, 1), std::exp(short_of_it) / z, 1e-12);
  EXPECT_EQ(floored.map().state, 0);
  // Without the floor the 1.7 m hang is 0.2 m too long for the reading and 1.4 m wins.
  Belief open = uniform_over(candidates);
  ASSERT_TRUE(apply_height_observation(open, candidates, observed_m, p));
  EXPECT_EQ(open.map().state, 1);
  // A floor at or above the gripper is an error, and the belief stays as it was.
  Belief before = uniform_over(candidates);
  for (double bad : {0.0, -1.0, std::nan("")}) {
    Belief belief = before;
    auto status = apply_height_observation(belief, candidates, observed_m, p, bad);
    ASSERT_FALSE(status) << bad;
    EXPECT_NE(status.error().message.find("floor"), std::string::npos);
    EXPECT_EQ(belief.probability(0, 0), before.probability(0, 0));
  }
}

TEST(HeightObservation, BadHeightsAndParametersAreErrorsAndLeaveTheBeliefAlone) {
  const auto& candidates = towels();
  Belief belief = uniform_over(candidates);
  const Belief before = belief;
  for (double bad : {-0.3, 0.0, std::nan(""), HUGE_VAL}) {
    auto status = apply_height_observation(belief, candidates, bad, EstimatorParameters{});
    ASSERT_FALSE(status) << bad;
    EXPECT_NE(status.error().message.find("height observation"), std::string::npos);
  }
  EstimatorParameters zero_sigma;
  zero_sigma.sigma_h_m = 0;
  auto status = apply_height_observation(belief, candidates, 0.5, zero_sigma);
  ASSERT_FALSE(status);
  EXPECT_NE(status.error().message.find("sigma_h_m"), std::string::npos);
  EXPECT_EQ(belief.log_probabilities(1)[0], before.log_probabilities(1)[0]);
}

}  // namespace
}  // namespace unfurl::estimate
