// The end-to-end evaluation's bookkeeping: failure causes from where a run stopped and what the
// truth says, and the Table II report. (The runs themselves are the world and the daemon: the
// daemon's system test and `unfurl-eval end-to-end` drive them.)
#include "unfurl/eval/end_to_end.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "../support/test_support.hpp"
#include "unfurl/garment/garment_spec.hpp"

namespace unfurl::eval {
namespace {

EndToEndRun failed(std::string reached, std::string reason) {
  EndToEndRun run;
  run.garment_id = "hand_towel";
  run.result = "failed";
  run.reached = std::move(reached);
  run.reason = std::move(reason);
  return run;
}

TEST(EndToEnd, FailuresAreClassifiedByWhatStoppedThem) {
  EXPECT_EQ(classify_end_to_end(failed("LowestPointRegrasp",
                                       "lowest point (behind it): the right arm cannot reach "
                                       "(0.07, 0.07, 0.41): no IK solution")),
            "unreachable");
  EndToEndRun wrong = failed("Reconfigure", "reconfigure step 1 of 3: ... is not built yet");
  wrong.identified_article = "hand_towel";
  wrong.article_correct = true;
  wrong.grasp_error_m = 0.2;
  EXPECT_EQ(classify_end_to_end(wrong), "wrong grasp state");
  // ... also when the plan from it then fails on reach (the cloth lies elsewhere).
  EndToEndRun misplaced = wrong;
  misplaced.reason = "reconfigure step 1 of 2: regrasp: the right arm cannot reach (0.81, 0, 0.79)";
  EXPECT_EQ(classify_end_to_end(misplaced), "wrong grasp state");
  wrong.grasp_error_m = 0.01;
  wrong.grasp_correct = true;
  EXPECT_EQ(classify_end_to_end(wrong), "not built");
  EndToEndRun multi = wrong;
  multi.multi_point_grasp = true;
  EXPECT_EQ(classify_end_to_end(multi), "multi-point grasp");
  EXPECT_EQ(classify_end_to_end(failed("PickUp", "pick up: the gripper closed on nothing")),
            "other");
  EndToEndRun done = wrong;
  done.result = "done";
  done.reason.clear();
  EXPECT_FALSE(done.success());  // done, but the truth does not show the desired pair held
  EXPECT_EQ(classify_end_to_end(done), "other");
  done.goal_error_m = 0.02;
  done.goal_correct = true;
  EXPECT_TRUE(done.success());
  EXPECT_EQ(classify_end_to_end(done), "");
  done.goal_correct = false;
  done.grasp_correct = false;  // done, from a wrong estimate of what was held
  EXPECT_FALSE(done.success());
  EXPECT_EQ(classify_end_to_end(done), "wrong grasp state");
}

TEST(EndToEnd, TheReportCountsRunsAndCauses) {
  std::vector<EndToEndRun> runs = {
      failed("PickUp", "pick up: the gripper closed on nothing"),
      failed("TwoPointView", "the left arm cannot reach (0.1, 0.0, 0.4) | really"),
      failed("Reconfigure", ""),
      failed("Reconfigure", ""),
  };
  // Two reached the goal, one of them after starting over.
  for (EndToEndRun* r : {&runs[2], &runs[3]}) r->result = "done", r->goal_correct = true;
  runs[2].attempts = 1;
  runs[3].attempts = 2;
  for (auto& r : runs) r.cause = classify_end_to_end(r);
  const std::string dir = ::testing::TempDir() + "/end_to_end_test";
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(write_end_to_end_report(dir, runs, "unfurl-eval end-to-end --runs 4"));
  std::ifstream in(dir + "/report.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string md = text.str();
  EXPECT_NE(md.find("| 4 | 2 | 1 | 0 | 0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| done | 2 | Reconfigure |"), std::string::npos) << md;
  EXPECT_NE(md.find("| unreachable | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| other | 1 |"), std::string::npos) << md;
  // A reason with a table separator in it does not break the row.
  EXPECT_NE(md.find("(0.1, 0.0, 0.4)   really |"), std::string::npos) << md;
  std::filesystem::remove_all(dir);
}

TEST(EndToEnd, HeldPointsAreReadFromATruthFileOrTheErrorSaysWhereItIsWrong) {
  const std::string dir = ::testing::TempDir() + "/held_points_test";
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const auto held = read_held_points(write(
      "truth.json",
      R"({"held":{"left":[{"sheet":"outline","uv_m":[0.13,0.0],"world_vertex":59}],)"
      R"("right":[{"sheet":"front","uv_m":[-0.09,0.08]},{"sheet":"back","uv_m":[-0.09,0.08]}]}})"));
  ASSERT_TRUE(held.ok()) << held.error().message;
  ASSERT_EQ((*held)[0].size(), 1u);
  ASSERT_EQ((*held)[1].size(), 2u);
  EXPECT_DOUBLE_EQ((*held)[0][0].x(), 0.13);
  EXPECT_DOUBLE_EQ((*held)[1][1].y(), 0.08);
  const auto refused = [&](const std::string& text, const std::string& needle) {
    const auto r = read_held_points(write("bad.json", text));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("bad.json"), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
  };
  refused("{\"held\":", "not JSON");
  refused(R"({"cloth":{}})", "no \"held\"");
  refused(R"({"held":{"left":[]}})", "held.right: not a list");
  refused(R"({"held":{"left":[{"uv_m":[0.1]}],"right":[]}})", "held.left[0].uv_m");
  EXPECT_FALSE(read_held_points(dir + "/missing.json").ok());
  std::filesystem::remove_all(dir);
}

// Each reconfigure step of a record against the truth after it: the pair meant and the held
// match's best, the truth of the attempt's own step file, the last step's from the end.
TEST(EndToEnd, EachStepIsScoredAgainstTheTruthAfterIt) {
  const std::string dir = ::testing::TempDir() + "/steps_against_truth_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto spec =
      garment::load_garment(testing_support::source_dir() + "/garments/test/hand_towel.yaml");
  ASSERT_TRUE(spec.ok());
  const auto built = garment::build_garment_mesh_near(*spec, 300);
  ASSERT_TRUE(built.ok());
  const garment::GarmentMesh& mesh = *built;
  const int top_left = mesh.landmarks.at("top_left"), top_right = mesh.landmarks.at("top_right");
  const int bottom_left = mesh.landmarks.at("bottom_left");
  const int bottom_right = mesh.landmarks.at("bottom_right");
  const auto uv = [&](int v) {
    return nlohmann::json::array({mesh.rest_uv_m(0, v), mesh.rest_uv_m(1, v)});
  };
  const auto truth = [&](int left, int right) {
    return nlohmann::json{{"held",
                           {{"left", {{{"sheet", "outline"}, {"uv_m", uv(left)}}}},
                            {"right", {{{"sheet", "outline"}, {"uv_m", uv(right)}}}}}}};
  };
  const auto step = [](int number, std::array<int, 2> to, std::optional<std::array<int, 2>> best) {
    nlohmann::json o = {{"kind", "reconfigure_step"}, {"step", number}, {"to", to}};
    if (best) o["held_match"] = {{"best", *best}};
    return nlohmann::json{{"type", "observation"}, {"data", {{"observation", o}}}}.dump();
  };
  {
    std::ofstream record(dir + "/run.jsonl");
    record << step(1, {top_left, top_right}, std::array{top_left, bottom_left}) << "\n"
           << "{ cut short\n"
           << nlohmann::json{{"type", "retry"}, {"data", {{"attempt", 2}}}}.dump() << "\n"
           << step(1, {bottom_left, top_right}, std::nullopt) << "\n"
           << step(2, {bottom_left, bottom_right}, std::nullopt) << "\n";
  }
  // Attempt 1's step held the pair it meant; attempt 2's first step has no truth kept, its
  // second (the last) ends holding the top corners.
  std::ofstream(dir + "/truth-after-step-1-1.json") << truth(top_left, top_right).dump();
  const std::array<std::vector<Eigen::Vector2d>, 2> end = {
      {{mesh.rest_uv_m.col(top_left)}, {mesh.rest_uv_m.col(top_right)}}};
  const auto steps = steps_against_truth(dir + "/run.jsonl", dir, mesh, end);
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0].attempt, 1);
  EXPECT_LT(steps[0].meant_error_m, 1e-6);
  EXPECT_EQ(steps[0].best, (std::array{top_left, bottom_left}));
  EXPECT_GT(steps[0].best_error_m, 0.3);  // the left side's corners for the top ones
  EXPECT_EQ(steps[1].attempt, 2);
  EXPECT_EQ(steps[1].best, steps[1].meant);
  EXPECT_TRUE(std::isinf(steps[1].meant_error_m));
  EXPECT_EQ(steps[2].step, 2);
  // The bottom corners for the top ones: a towel turned over, no error up to its symmetries.
  EXPECT_LT(steps[2].meant_error_m, 1e-6);
  EXPECT_EQ(steps[2].meant_error_m, steps[2].best_error_m);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace unfurl::eval
