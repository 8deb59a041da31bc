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
