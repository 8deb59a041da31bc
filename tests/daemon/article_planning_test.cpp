// The daemon's planning for an identified article: the pair table computed in shards and kept in
// tables_dir, read back on the next run, and a plan to the desired pair on the small towel.
#include "unfurl/daemon/article_planning.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "../support/test_support.hpp"
#include "unfurl/estimate/candidate_set.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/plan/planner_config.hpp"
#include "unfurl/robot/robot_model.hpp"

namespace unfurl::daemon {
namespace {

using testing_support::require;
using testing_support::source_dir;

// The hand towel made small (0.25 × 0.40 m at ~100 triangles: a pair table in a few seconds).
estimate::CandidateArticle small_towel_candidate(ThreadPool& pool) {
  const auto towel =
      require(garment::load_garment(source_dir() + "/garments/test/hand_towel.yaml"));
  const auto narrow = require(garment::make_variant(towel, "width_m", -0.25));
  const auto small = require(garment::make_variant(narrow, "length_m", -0.50));
  estimate::CandidateOptions options;
  options.target_triangles = 100;
  return require(estimate::build_candidate(small, pool, options));
}

TEST(ArticlePlanning, ComputesKeepsAndRereadsThePairTableAndPlansToTheDesiredPair) {
  ThreadPool pool(2);
  const estimate::CandidateArticle towel = small_towel_candidate(pool);
  const auto robot = require(robot::load_robot_model(source_dir() + "/firmware-config/pr2.yaml"))
                         .with_base_travel(-0.5);
  const auto config =
      require(plan::load_planner_config(source_dir() + "/firmware-config/planner.yaml"));
  const std::string dir = ::testing::TempDir() + "/article_planning_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);

  size_t last_done = 0, calls = 0;
  auto first = prepare_article_planning(towel, robot, config, dir, pool, [&](size_t done, size_t) {
    EXPECT_GT(done, last_done);
    last_done = done;
    ++calls;
  });
  ASSERT_TRUE(first) << first.error().message;
  const size_t pairs = sim::pair_count(towel.vertex_count());
  EXPECT_EQ(last_done, pairs);
  EXPECT_EQ(calls, 16u);
  ASSERT_EQ((*first)->pairs.records.size(), pairs);
  for (size_t k = 1; k < pairs; ++k) {
    const auto& a = (*first)->pairs.records[k - 1];
    const auto& b = (*first)->pairs.records[k];
    ASSERT_LT(std::pair(a.first, a.second), std::pair(b.first, b.second))
        << "out of order at " << k;
  }
  EXPECT_EQ((*first)->pairs_source.rfind("computed, kept in ", 0), 0u) << (*first)->pairs_source;
  EXPECT_TRUE(std::filesystem::exists(pair_table_path(dir, towel)));
  // The planner plans on the robot at the table, wherever the base was.
  EXPECT_EQ((*first)->robot_at_table.base_travel_m, 0.0);

  auto second = prepare_article_planning(towel, robot, config, dir, pool,
                                         [&](size_t, size_t) { ADD_FAILURE() << "recomputed"; });
  ASSERT_TRUE(second) << second.error().message;
  EXPECT_EQ((*second)->pairs_source, "read " + pair_table_path(dir, towel));
  ASSERT_EQ((*second)->pairs.records.size(), pairs);
  for (size_t k = 0; k < pairs; k += 97) {
    EXPECT_EQ((*second)->pairs.records[k].positions_m, (*first)->pairs.records[k].positions_m);
  }

  // From the bottom corners (as a lowest-point regrasp sequence often leaves it) to the desired
  // top corners: the last step ends at the desired pair, in either gripper order.
  const auto& landmarks = towel.garment->landmarks;
  const plan::GraspState start{landmarks.at("bottom_left"), landmarks.at("bottom_right")};
  const auto desired = towel.garment->desired;
  plan::PlanOutcome outcome = (*second)->planner->plan(start, desired);
  ASSERT_TRUE(outcome.ok()) << plan::to_string(outcome.reason) << ": " << outcome.explanation;
  ASSERT_FALSE(outcome.plan->steps.empty());
  const plan::GraspState end = outcome.plan->steps.back().to;
  EXPECT_TRUE((end.left == desired[0] && end.right == desired[1]) ||
              (end.left == desired[1] && end.right == desired[0]));
  const nlohmann::json shown = plan_to_json(**second, start, *outcome.plan);
  EXPECT_EQ(shown["steps"].size(), outcome.plan->steps.size());
  EXPECT_NE(shown["start"][0].get<std::string>().find("(bottom_left)"), std::string::npos)
      << shown.dump();
  EXPECT_NE(shown["desired"].dump().find("(top_left)"), std::string::npos) << shown.dump();
  std::filesystem::remove_all(dir);
}

TEST(ArticlePlanning, ACandidateOfTablesOnlyIsRefused) {
  ThreadPool pool(1);
  estimate::CandidateArticle tables_only;
  tables_only.id = "bare";
  const auto robot = require(robot::load_robot_model(source_dir() + "/firmware-config/pr2.yaml"));
  auto refused = prepare_article_planning(tables_only, robot, {}, "", pool);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("bare: no mesh to plan on"), std::string::npos)
      << refused.error().message;
}

}  // namespace
}  // namespace unfurl::daemon
