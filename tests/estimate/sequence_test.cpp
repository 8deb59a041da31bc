// A simulated disambiguation sequence: heights and lowest-point regrasps drawn from the SAME
// hanging tables the estimator uses, with noise of the model's own σ_h.
//
// This is a unit test of the arithmetic (the updates compose, the belief converges when the
// model is exactly right), NOT an evaluation of the estimator: issue #4's rule is that the
// estimator is never tested against itself. The real evaluation runs in the independent world
// (MuJoCo cloth, its own noisy garments; `unfurl-eval disambiguation`).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "test_articles.hpp"
#include "unfurl/estimate/estimator.hpp"
#include "unfurl/estimate/height_model.hpp"
#include "unfurl/estimate/transition.hpp"

namespace unfurl::estimate {
namespace {

struct SequenceOutcome {
  int runs = 0;
  int article_right = 0;     // MAP article is the true one
  int held_in_top_four = 0;  // the vertex really held is among the four most probable states
};

// `runs` sequences, the true article cycling through the candidates, each starting at a random
// vertex: height, then `regrasps` times (lowest-point regrasp, height).
SequenceOutcome run_sequences(const std::vector<CandidateArticle>& candidates, int regrasps,
                              int runs, unsigned seed) {
  std::vector<int> counts;
  for (const auto& c : candidates) counts.push_back(c.vertex_count());
  const EstimatorParameters parameters;
  std::mt19937 rng(seed);
  std::normal_distribution<double> height_noise(parameters.mu_m, parameters.sigma_h_m);
  SequenceOutcome outcome;
  outcome.runs = runs;
  for (int run = 0; run < runs; ++run) {
    const int truth = run % int(candidates.size());
    const auto& hanging = candidates[truth].hanging;
    int held = std::uniform_int_distribution<int>(0, hanging.vertex_count - 1)(rng);
    Belief belief = Belief::uniform_one_gripper(counts);
    for (int step = 0; step <= regrasps; ++step) {
      const double observed = std::max(0.01, hanging.height_m[held] + height_noise(rng));
      EXPECT_TRUE(apply_height_observation(belief, candidates, observed, parameters));
      if (step == regrasps) break;
      const auto row = lowest_point_row(hanging, held, parameters.lambda_per_m);
      held = std::discrete_distribution<int>(row.begin(), row.end())(rng);
      apply_lowest_point_transition(belief, candidates, parameters);
      belief.prune_by_mass();
    }
    outcome.article_right += belief.map().article == truth;
    for (const auto& state : belief.top_k(4)) {
      outcome.held_in_top_four += state.article == truth && state.grasp.first_vertex == held;
    }
  }
  return outcome;
}

TEST(SelfConsistentSequence, IdentifiesTowelsOfClearlyDifferentSizesAndTheHeldCorner) {
  const auto outcome = run_sequences(testing::towels(), 3, 60, 2011);
  EXPECT_GE(outcome.article_right, 57);
  // A towel has four symmetric corners, so the held one can only be narrowed to a few states.
  EXPECT_GE(outcome.held_in_top_four, 40);
}

TEST(SelfConsistentSequence, RegraspsResolveTwoTowelsTenCentimetresApart) {
  // One height leaves a 10 cm length difference ambiguous (a middle-edge hang of the longer towel
  // is as tall as a corner hang of the shorter); after the regrasps converge to corners it is not.
  const auto first_height_only = run_sequences(testing::close_towels(), 0, 60, 7);
  const auto three_regrasps = run_sequences(testing::close_towels(), 3, 60, 7);
  EXPECT_GE(three_regrasps.article_right, 51);
  EXPECT_GT(three_regrasps.article_right, first_height_only.article_right + 10);
}

void expect_same_one_gripper_belief(const Belief& actual, const Belief& expected) {
  for (int a = 0; a < expected.article_count(); ++a) {
    for (int i = 0; i < expected.state_count(a); ++i) {
      EXPECT_NEAR(actual.probability(a, i), expected.probability(a, i), 1e-12) << a << " " << i;
    }
  }
}

double largest_difference(const Belief& a, const Belief& b) {
  double largest = 0;
  for (int k = 0; k < a.article_count(); ++k) {
    for (int i = 0; i < a.state_count(k); ++i) {
      largest = std::max(largest, std::abs(a.probability(k, i) - b.probability(k, i)));
    }
  }
  return largest;
}

// The fold part of a transition reads the height of the hold it starts from: the estimator hands
// the last height applied for the present hold to the next transition, and none after a grasp.
TEST(Estimator, HandsTheHoldsHeightToTheNextTransitionAndForgetsItAfterTheGrasp) {
  const auto& candidates = testing::towels();
  EstimatorParameters parameters;
  parameters.lambda_per_m = 40;
  parameters.lowest_point_outlier_fraction = 0.05;
  parameters.fold_shortfall_m = 0.05;
  parameters.fold_softness_m = 0.02;
  ThreadPool pool(1);
  PairSimulationCache cache;
  Estimator estimator(candidates, parameters, cache, pool);
  const double short_m = 0.5 * candidates[0].hanging.height_m[0];
  ASSERT_TRUE(estimator.observe_height_m(short_m));
  ASSERT_TRUE(estimator.lowest_point_regrasp());

  std::vector<int> counts;
  for (const auto& c : candidates) counts.push_back(c.vertex_count());
  Belief with = Belief::uniform_one_gripper(counts);
  ASSERT_TRUE(apply_height_observation(with, candidates, short_m, parameters));
  with.prune_by_mass();
  Belief without = with;
  apply_lowest_point_transition(with, candidates, parameters, {short_m});
  with.prune_by_mass();
  apply_lowest_point_transition(without, candidates, parameters);
  without.prune_by_mass();
  expect_same_one_gripper_belief(estimator.belief(), with);
  const double differs = largest_difference(with, without);
  EXPECT_GT(differs, 1e-3) << "the height must matter for this test to mean anything";

  // No height for the new hold: the next transition has no fold part.
  ASSERT_TRUE(estimator.lowest_point_regrasp());
  apply_lowest_point_transition(with, candidates, parameters);
  with.prune_by_mass();
  expect_same_one_gripper_belief(estimator.belief(), with);
}

TEST(Estimator, HandsTheFloorBelowTheHoldToItsHeightAndTransitionAndForgetsItAfterTheGrasp) {
  const auto& candidates = testing::towels();
  EstimatorParameters parameters;
  parameters.lambda_per_m = 40;
  parameters.lowest_point_outlier_fraction = 0.05;
  ThreadPool pool(1);
  PairSimulationCache cache;
  Estimator estimator(candidates, parameters, cache, pool);
  float tallest_m = 0;
  for (const auto& c : candidates) {
    tallest_m = std::max(tallest_m,
                         *std::max_element(c.hanging.height_m.begin(), c.hanging.height_m.end()));
  }
  // Half the tallest hang: most of the towels' holds reach the floor.
  const double floor_m = 0.5 * tallest_m, observed_m = floor_m - 0.01;
  for (double bad : {0.0, -0.2, std::nan(""), HUGE_VAL}) {
    auto status = estimator.set_holder_above_floor_m(bad);
    ASSERT_FALSE(status) << bad;
    EXPECT_NE(status.error().message.find("above the floor"), std::string::npos);
  }
  ASSERT_TRUE(estimator.set_holder_above_floor_m(floor_m));
  ASSERT_TRUE(estimator.observe_height_m(observed_m));
  ASSERT_TRUE(estimator.lowest_point_regrasp());

  std::vector<int> counts;
  for (const auto& c : candidates) counts.push_back(c.vertex_count());
  Belief with = Belief::uniform_one_gripper(counts);
  ASSERT_TRUE(apply_height_observation(with, candidates, observed_m, parameters, floor_m));
  with.prune_by_mass();
  Belief without = Belief::uniform_one_gripper(counts);
  ASSERT_TRUE(apply_height_observation(without, candidates, observed_m, parameters));
  without.prune_by_mass();
  apply_lowest_point_transition(with, candidates, parameters, {observed_m, floor_m});
  with.prune_by_mass();
  apply_lowest_point_transition(without, candidates, parameters, {observed_m});
  without.prune_by_mass();
  expect_same_one_gripper_belief(estimator.belief(), with);
  const double differs = largest_difference(with, without);
  EXPECT_GT(differs, 1e-3) << "the floor must matter for this test to mean anything";

  // The new hold is not known to be above the floor until it is said again.
  ASSERT_TRUE(estimator.lowest_point_regrasp());
  apply_lowest_point_transition(with, candidates, parameters);
  with.prune_by_mass();
  expect_same_one_gripper_belief(estimator.belief(), with);
}

}  // namespace
}  // namespace unfurl::estimate
