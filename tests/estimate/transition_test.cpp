#include "unfurl/estimate/transition.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "test_articles.hpp"

namespace unfurl::estimate {
namespace {

using testing::towels;

TEST(LowestPointRow, IsASoftmaxOfTheDepths) {
  const auto article = testing::hand_built({{0, 0.1f, 0.3f}, {0.2f, 0, 0.2f}, {0.3f, 0.1f, 0}});
  const auto row = lowest_point_row(article.hanging, 0, 10.0);
  const double z = 1 + std::exp(1.0) + std::exp(3.0);
  EXPECT_NEAR(row[0], 1 / z, 1e-7);
  EXPECT_NEAR(row[1], std::exp(1.0) / z, 1e-6);
  EXPECT_NEAR(row[2], std::exp(3.0) / z, 1e-6);
  // Equal depths, equal chances; λ = 0 is uniform.
  const auto tied = lowest_point_row(article.hanging, 1, 10.0);
  EXPECT_DOUBLE_EQ(tied[0], tied[2]);
  for (double p : lowest_point_row(article.hanging, 2, 0.0)) EXPECT_NEAR(p, 1.0 / 3, 1e-15);
  // A huge λ overflows nothing: all mass on the deepest vertex.
  const auto sharp = lowest_point_row(article.hanging, 0, 1e6);
  EXPECT_EQ(sharp[2], 1.0);
  EXPECT_EQ(sharp[0], 0.0);
}

TEST(LowestPointRow, WithAnOutlierFractionIsMixedWithAUniformRow) {
  const auto article = testing::hand_built({{0, 0.1f, 0.3f}, {0.2f, 0, 0.2f}, {0.3f, 0.1f, 0}});
  const auto softmax = lowest_point_row(article.hanging, 0, 10.0);
  const auto mixed = lowest_point_row(article.hanging, 0, 10.0, 0.3);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(mixed[j], 0.7 * softmax[j] + 0.1, 1e-12) << j;
  // However sharp λ, no vertex is ruled out.
  const auto sharp = lowest_point_row(article.hanging, 0, 1e6, 0.3);
  EXPECT_NEAR(sharp[0], 0.1, 1e-12);
  EXPECT_NEAR(sharp[2], 0.8, 1e-12);
}

TEST(FloorBelowTheHold, EveryVertexTheSimulationHangsBelowTheFloorIsEquallyLikelyTheLowest) {
  // Held by vertex 0 1.5 m above the floor: vertices 2 and 3 would hang below it, so both lie
  // on the floor and either can be the lowest point; without the floor 3 is e^{λ·0.1} likelier.
  const auto article = testing::hand_built(
      {{0, 0.5f, 1.6f, 1.7f}, {0.5f, 0, 1.1f, 1.2f}, {1.6f, 1.1f, 0, 0.1f}, {1.7f, 1.2f, 0.1f, 0}});
  EstimatorParameters p;
  p.lambda_per_m = 94;
  p.lowest_point_outlier_fraction = 0;
  const auto open = lowest_point_row(article.hanging, 0, p, {});
  const double apart = std::exp(94 * (double(1.7f) - double(1.6f)));
  EXPECT_NEAR(open[3] / open[2], apart, 1e-9 * apart);
  const auto floored = lowest_point_row(article.hanging, 0, p, {std::nullopt, 1.5});
  EXPECT_NEAR(floored[2], floored[3], 1e-15);
  EXPECT_NEAR(floored[2], 1 / (2 + std::exp(-94.0)), 1e-12);
  EXPECT_NEAR(std::accumulate(floored.begin(), floored.end(), 0.0), 1.0, 1e-12);
  // Above every hang the floor changes nothing.
  const auto high = lowest_point_row(article.hanging, 0, p, {std::nullopt, 1.71});
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(high[j], open[j], 1e-15) << j;

  // The second grasp and the transitions use the same rows.
  const auto second = second_grasp_row(article.hanging, 1, p, {std::nullopt, 1.0});
  EXPECT_EQ(second[1], 0.0);
  EXPECT_NEAR(second[2], second[3], 1e-15);
  EXPECT_NEAR(second[2], 1 / (2 + std::exp(-94 * 0.5)), 1e-12);
  const std::vector<CandidateArticle> candidates{article};
  const std::vector<int> counts{4};
  Belief belief = Belief::uniform_one_gripper(counts);
  for (int i = 1; i < 4; ++i) belief.log_probabilities(0)[i] = -HUGE_VAL;
  const Belief one = belief;
  apply_lowest_point_transition(belief, candidates, p, {std::nullopt, 1.5});
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(belief.probability(0, j), floored[j], 1e-12) << j;
  const Belief two =
      second_grasp_transition(one, candidates, p, Gripper::right, {std::nullopt, 1.5});
  for (int s = 0; s < two.state_count(0); ++s) {
    const GraspState g = two.grasp_state(0, s);
    EXPECT_EQ(g.second_vertex, 0);
    EXPECT_NEAR(two.probability(0, s), floored[size_t(g.first_vertex)], 1e-12) << s;
  }
}

TEST(LowestPointRow, RowsOfASimulatedTowelSumToOneAndFavourTheLowestVertices) {
  const auto& towel = towels()[0];
  const auto& hanging = towel.hanging;
  const int n = towel.vertex_count();
  for (int held = 0; held < n; held += 5) {
    const auto row = lowest_point_row(hanging, held, 40.0);
    EXPECT_NEAR(std::accumulate(row.begin(), row.end(), 0.0), 1.0, 1e-12) << held;
    // The vertex hanging farthest below the held one is the likeliest; deeper is likelier.
    const int deepest = int(std::max_element(&hanging.depth_m[size_t(held) * n],
                                             &hanging.depth_m[size_t(held) * n] + n) -
                            &hanging.depth_m[size_t(held) * n]);
    EXPECT_EQ(std::max_element(row.begin(), row.end()) - row.begin(), deepest) << held;
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        if (hanging.depth(held, j) > hanging.depth(held, k)) {
          ASSERT_GT(row[j], row[k]);
        }
      }
    }
    // Most of the mass is on the vertices within 10 cm of the lowest.
    double near_bottom = 0;
    for (int j = 0; j < n; ++j) {
      if (hanging.depth(held, j) >= hanging.height_m[held] - 0.10f) near_bottom += row[j];
    }
    EXPECT_GT(near_bottom, 0.9) << held;
  }
}

TEST(LowestPointTransition, OfAPointMassIsThatRow) {
  const auto& candidates = towels();
  std::vector<int> counts;
  for (const auto& c : candidates) counts.push_back(c.vertex_count());
  Belief belief = Belief::uniform_one_gripper(counts);
  const int article = 1, held = 3;
  for (int a = 0; a < belief.article_count(); ++a) {
    for (double& v : belief.log_probabilities(a)) v = -std::numeric_limits<double>::infinity();
  }
  belief.log_probabilities(article)[held] = 0;
  const EstimatorParameters parameters;
  apply_lowest_point_transition(belief, candidates, parameters);
  const auto row = lowest_point_row(candidates[article].hanging, held, parameters.lambda_per_m);
  for (int j = 0; j < candidates[article].vertex_count(); ++j) {
    EXPECT_NEAR(belief.probability(article, j), row[j], 1e-12 + 1e-9 * row[j]) << j;
  }
  EXPECT_EQ(belief.article_marginal()[0], 0.0);
  EXPECT_EQ(belief.article_marginal()[2], 0.0);
}

// A non-uniform one-gripper belief over the three towels: article masses 0.2/0.3/0.5, and
// within each vertex i's log-probability falling by `slope` per vertex.
Belief uneven_one_gripper_belief(const std::vector<CandidateArticle>& candidates, double slope) {
  std::vector<int> counts;
  for (const auto& c : candidates) counts.push_back(c.vertex_count());
  Belief belief = Belief::uniform_one_gripper(counts);
  const double article_mass[] = {0.2, 0.3, 0.5};
  for (int a = 0; a < 3; ++a) {
    auto log_p = belief.log_probabilities(a);
    for (size_t i = 0; i < log_p.size(); ++i) log_p[i] = std::log(article_mass[a]) - slope * i;
  }
  EXPECT_TRUE(belief.normalise());
  return belief;
}

TEST(LowestPointTransition, MixesRowsByTheBeliefAndKeepsTheArticleMarginal) {
  const auto& candidates = towels();
  Belief belief = uneven_one_gripper_belief(candidates, 0.1);
  const Belief start = belief;
  EstimatorParameters parameters;
  for (const double outlier : {0.0, 0.15}) {
    SCOPED_TRACE(outlier);
    parameters.lowest_point_outlier_fraction = outlier;
    belief = start;
    const Belief before = belief;
    apply_lowest_point_transition(belief, candidates, parameters);
    const auto marginal_before = before.article_marginal(),
               marginal_after = belief.article_marginal();
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(marginal_after[a], marginal_before[a], 1e-12);
      // P'(j) = Σ_i P(i) T(i → j), summed here the slow way.
      const int n = candidates[a].vertex_count();
      std::vector<double> expected(size_t(n), 0.0);
      for (int i = 0; i < n; ++i) {
        const auto row = lowest_point_row(candidates[a].hanging, i, parameters.lambda_per_m,
                                          parameters.lowest_point_outlier_fraction);
        for (int j = 0; j < n; ++j) expected[j] += before.probability(a, i) * row[j];
      }
      for (int j = 0; j < n; ++j) EXPECT_NEAR(belief.probability(a, j), expected[j], 1e-12) << j;
    }
    // The lowest-point regrasp concentrates the belief (§IV-A: it converges to few regions).
    EXPECT_LT(belief.entropy_nats(), before.entropy_nats());
  }
}

TEST(LowestPointTransition, RejectsABeliefThatDoesNotMatchTheCandidates) {
  Belief belief = Belief::uniform_one_gripper(std::vector<int>{5});
  const EstimatorParameters parameters;
  EXPECT_THROW(apply_lowest_point_transition(belief, towels(), parameters), std::invalid_argument);
}

TEST(FoldedHang, AHoldThatReadShortSpreadsTheLowestPointOverTheVerticesHangingThatDeep) {
  const auto& candidates = towels();
  const auto& hanging = candidates[0].hanging;
  const int n = candidates[0].vertex_count();
  const int held = 0;
  const double simulated_m = hanging.height_m[held];
  EstimatorParameters p;
  p.lambda_per_m = 40;
  p.lowest_point_outlier_fraction = 0.1;
  p.mu_m = -0.02;
  p.sigma_h_m = 0.01;
  // Without the fold part a height changes nothing: the paper's row with the outliers.
  const auto plain = lowest_point_row(hanging, held, p.lambda_per_m, 0.1);
  EXPECT_EQ(fold_probability(simulated_m, 0.1, p), 0.0);
  const auto unfolded = lowest_point_row(hanging, held, p, {0.5 * simulated_m});
  for (int j = 0; j < n; ++j) EXPECT_NEAR(unfolded[j], plain[j], 1e-15) << j;

  p.fold_shortfall_m = 0.1;
  p.fold_softness_m = 0.02;
  EXPECT_NEAR(fold_probability(simulated_m, simulated_m + p.mu_m - 0.1, p), 0.5, 1e-12);
  EXPECT_LT(fold_probability(simulated_m, simulated_m + p.mu_m, p), 0.01);
  EXPECT_GT(fold_probability(simulated_m, simulated_m + p.mu_m - 0.3, p), 0.99);

  // The hold read half its simulated line: folded, its lowest point one of the vertices that
  // hang at least that deep in the simulation.
  const double lifted_to_m = 0.5 * simulated_m;
  const double observed_m = lifted_to_m + p.mu_m;
  const auto fold = fold_row(hanging, held, observed_m, p);
  EXPECT_NEAR(std::accumulate(fold.begin(), fold.end(), 0.0), 1.0, 1e-12);
  const double largest = *std::max_element(fold.begin(), fold.end());
  int shallow = 0;
  for (int j = 0; j < n; ++j) {
    if (hanging.depth(held, j) < lifted_to_m - 3 * p.sigma_h_m) {
      ++shallow;
      EXPECT_LT(fold[j], 2e-3 * largest) << j;
    }
    if (hanging.depth(held, j) > lifted_to_m + 3 * p.sigma_h_m) {
      EXPECT_GT(fold[j], 0.99 * largest) << j;
    }
  }
  EXPECT_GT(shallow, 0);
  const double phi = fold_probability(simulated_m, observed_m, p);
  EXPECT_GT(phi, 0.5);
  const auto softmax = lowest_point_row(hanging, held, p.lambda_per_m, 0.0);
  const auto row = lowest_point_row(hanging, held, p, {observed_m});
  for (int j = 0; j < n; ++j) {
    EXPECT_NEAR(row[j], 0.9 * ((1 - phi) * softmax[j] + phi * fold[j]) + 0.1 / n, 1e-12) << j;
  }
  const auto deepest = std::max_element(plain.begin(), plain.end()) - plain.begin();
  EXPECT_LT(row[size_t(deepest)], 0.6 * plain[size_t(deepest)]);

  // The transitions use those rows: a point mass on `held` becomes the row, and the second
  // grasp's pairs the row without `held`.
  std::vector<int> counts;
  for (const auto& c : candidates) counts.push_back(c.vertex_count());
  Belief belief = Belief::uniform_one_gripper(counts);
  for (int a = 0; a < belief.article_count(); ++a) {
    for (double& v : belief.log_probabilities(a)) v = -std::numeric_limits<double>::infinity();
  }
  belief.log_probabilities(0)[held] = 0;
  const Belief one = belief;
  apply_lowest_point_transition(belief, candidates, p, {observed_m});
  for (int j = 0; j < n; ++j) EXPECT_NEAR(belief.probability(0, j), row[j], 1e-12) << j;
  const Belief two = second_grasp_transition(one, candidates, p, Gripper::left, {observed_m});
  const auto second = second_grasp_row(hanging, held, p, {observed_m});
  EXPECT_EQ(second[held], 0.0);
  EXPECT_NEAR(std::accumulate(second.begin(), second.end(), 0.0), 1.0, 1e-12);
  for (int s = 0; s < two.state_count(0); ++s) {
    const GraspState g = two.grasp_state(0, s);
    EXPECT_EQ(g.first_vertex, held);
    EXPECT_NEAR(two.probability(0, s), second[size_t(g.second_vertex)], 1e-8) << s;
  }
  const auto mixed = [&](int j) { return (1 - phi) * softmax[j] + phi * fold[j]; };
  for (int j = 0; j < n; ++j) {
    if (j == held) continue;
    EXPECT_NEAR(second[j], 0.9 * mixed(j) / (1 - mixed(held)) + 0.1 / (n - 1), 1e-12) << j;
  }
}

// Letting one gripper go after a second grasp gives back what the kept gripper held (nothing is
// learnt by letting go); letting the holder go leaves the second grasp's distribution.
TEST(ReleaseTransition, KeepsTheKeptGrippersMarginal) {
  const auto& candidates = towels();
  std::vector<int> counts;
  for (const auto& c : candidates) counts.push_back(c.vertex_count());
  const Belief one = uneven_one_gripper_belief(candidates, 0.2);
  EstimatorParameters parameters;
  parameters.lowest_point_outlier_fraction = 0.1;
  for (const Gripper holding : {Gripper::left, Gripper::right}) {
    SCOPED_TRACE(holding == Gripper::left ? "held on the left" : "held on the right");
    const Belief two = second_grasp_transition(one, candidates, parameters, holding);
    const Gripper free = holding == Gripper::left ? Gripper::right : Gripper::left;
    const Belief kept = release_transition(two, candidates, free);
    ASSERT_EQ(kept.phase(), GraspPhase::one_gripper);
    // The second grasp prunes up to kPrunedMassBound of the mass.
    for (int a = 0; a < 3; ++a) {
      for (int i = 0; i < counts[a]; ++i) {
        EXPECT_NEAR(kept.probability(a, i), one.probability(a, i), 1e-8) << a << " " << i;
      }
    }
    // The holder let go: the second grasp's distribution, Σ_i P(i) T'(i → j).
    const Belief taken = release_transition(two, candidates, holding);
    for (int a = 0; a < 3; ++a) {
      std::vector<double> expected(size_t(counts[a]), 0.0);
      for (int s = 0; s < two.state_count(a); ++s) {
        const GraspState g = two.grasp_state(a, s);
        expected[size_t(holding == Gripper::left ? g.second_vertex : g.first_vertex)] +=
            two.probability(a, s);
      }
      double differs = 0;
      for (int j = 0; j < counts[a]; ++j) {
        EXPECT_NEAR(taken.probability(a, j), expected[j], 1e-12) << j;
        differs += std::abs(expected[j] - one.probability(a, j));
      }
      EXPECT_GT(differs, 1e-3);  // not the holder's distribution again
    }
  }
  EXPECT_THROW(release_transition(one, candidates, Gripper::left), std::invalid_argument);
}

}  // namespace
}  // namespace unfurl::estimate
