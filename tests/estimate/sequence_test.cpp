// A simulated disambiguation sequence: heights and lowest-point regrasps drawn from the SAME
// hanging tables the estimator uses, with noise of the model's own σ_h.
//
// This is a unit test of the arithmetic (the updates compose, the belief converges when the
// model is exactly right), NOT an evaluation of the estimator: issue #4's rule is that the
// estimator is never tested against itself. The real evaluation runs in the independent world
// (MuJoCo cloth, its own noisy garments; `unfurl-eval disambiguation`).
#include <gtest/gtest.h>

#include <random>

#include "test_articles.hpp"
#include "unfurl/estimate/height_model.hpp"
#include "unfurl/estimate/transition.hpp"

namespace unfurl::estimate {
namespace {

using testing::towels;

TEST(SelfConsistentSequence, ConvergesToTheTrueArticleMostOfTheTime) {
  const auto& candidates = towels();
  std::vector<int> counts;
  for (const auto& c : candidates) counts.push_back(c.vertex_count());
  const EstimatorParameters parameters;
  std::mt19937 rng(2011);
  std::normal_distribution<double> height_noise(parameters.mu_m, parameters.sigma_h_m);

  const int runs = 30, regrasps = 3;
  int article_right = 0, vertex_in_top_four = 0;
  for (int run = 0; run < runs; ++run) {
    const int truth = run % 3;
    const auto& hanging = candidates[truth].hanging;
    int held = std::uniform_int_distribution<int>(0, hanging.vertex_count - 1)(rng);
    Belief belief = Belief::uniform_one_gripper(counts);
    for (int step = 0; step <= regrasps; ++step) {
      const double observed = std::max(0.01, hanging.height_m[held] + height_noise(rng));
      ASSERT_TRUE(apply_height_observation(belief, candidates, observed, parameters));
      if (step == regrasps) break;
      const auto row = lowest_point_row(hanging, held, parameters.lambda_per_m);
      held = std::discrete_distribution<int>(row.begin(), row.end())(rng);
      apply_lowest_point_transition(belief, candidates, parameters);
      belief.prune_by_mass();
    }
    article_right += belief.map().article == truth;
    // A towel has four symmetric corners; the held one should be among the top few states.
    for (const auto& state : belief.top_k(4)) {
      vertex_in_top_four += state.article == truth && state.grasp.first_vertex == held;
    }
  }
  EXPECT_GE(article_right, runs * 9 / 10);
  EXPECT_GE(vertex_in_top_four, runs * 2 / 3);
}

}  // namespace
}  // namespace unfurl::estimate
