// The one-run report (what `make demo` leaves): from a run record it draws a belief picture per
// belief line, the estimate and the plan on the article's rest shape, copies unfurld's pictures,
// and says what went wrong — a failed step's error, a record line that is not JSON — instead of
// losing it.
#include "unfurl/eval/run_report.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "../support/test_support.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/vision/render.hpp"

namespace unfurl::eval {
namespace {

using nlohmann::json;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

json line(const std::string& type, double t_s, json data) {
  return {{"type", type}, {"t_s", t_s}, {"run", "run-000001"}, {"data", std::move(data)}};
}

class RunReport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/run_report_test";
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_ + "/run/state/runs/run-000001");
    record_ = dir_ + "/run/state/runs/run-000001.jsonl";
    candidates_ = testing_support::source_dir() + "/garments/test";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  void write_record(const std::vector<std::string>& lines) {
    std::ofstream out(record_);
    for (const auto& l : lines) out << l << "\n";
  }

  std::string dir_, record_, candidates_;
};

TEST_F(RunReport, DrawsEveryBeliefTheEstimateAndThePlanAndKeepsWhatFailed) {
  const json articles = {{"hand_towel", 0.9}, {"tshirt_m", 0.1}};
  write_record({
      line("start", 0, {{"articles", json::array()}}).dump(),
      line("state", 0, {{"state", "PickUp"}}).dump(),
      line("observation", 12,
           {{"state", "PickUp"}, {"summary", "picked up with the left gripper"}, {"took_s", 12.0}})
          .dump(),
      line("belief", 20,
           {{"phase", "one_gripper"},
            {"entropy_nats", 3.2},
            {"articles", articles},
            {"top", json::array({{{"article", "hand_towel"},
                                  {"first_vertex", 0},
                                  {"second_vertex", -1},
                                  {"probability", 0.4}}})}})
          .dump(),
      "{ this line was cut short by a crash",
      line("belief", 60,
           {{"phase", "two_grippers"},
            {"entropy_nats", 1.1},
            {"articles", articles},
            {"top", json::array({{{"article", "hand_towel"},
                                  {"first_vertex", 0},
                                  {"second_vertex", 5},
                                  {"probability", 0.7}}})}})
          .dump(),
      line("plan", 61,
           {{"state", "Plan"},
            {"summary", "plan for hand_towel: 1 regrasp"},
            {"took_s", 1.0},
            {"observation",
             {{"start", json::array({"0 (bottom_left)", "5"})},
              {"steps", json::array({{{"from", json::array({"0 (bottom_left)", "5"})},
                                      {"to", json::array({"7", "9"})}}})}}}})
          .dump(),
      line("observation", 90,
           {{"state", "Reconfigure"}, {"error", "step 1: the left arm cannot reach (1, 2, 3)"}})
          .dump(),
      line("end", 95, {{"result", "failed"}, {"reason", "Reconfigure: the left arm cannot reach"}})
          .dump(),
  });
  ASSERT_TRUE(vision::write_png(dir_ + "/run/state/runs/run-000001/step-1-laid.png",
                                cv::Mat3b(20, 30, cv::Vec3b(0, 200, 0))));

  EndToEndRun run;
  run.garment_id = "hand_towel";
  run.seed = 7;
  run.dir = dir_ + "/run";
  run.record_path = record_;
  run.result = "failed";
  run.reached = "Reconfigure";
  run.reason = "Reconfigure: the left arm cannot reach";
  run.identified_article = "hand_towel";
  run.article_correct = true;
  run.map_vertices = {0, 5};
  run.held_at_identify_uv_m = {{{Eigen::Vector2d(0.0, 0.0)}, {Eigen::Vector2d(0.5, 0.0)}}};
  run.held_at_end_uv_m = run.held_at_identify_uv_m;
  run.plan_steps = 1;
  StepAgainstTruth step;
  step.step = 1;
  step.meant = {7, 9};
  step.best = {7, 12};
  step.meant_error_m = 0.123;
  run.steps = {step};
  run.cause = classify_end_to_end(run);
  const std::string out = dir_ + "/report";
  // A picture of an earlier report there goes; what is not the report's own stays.
  std::filesystem::create_directories(out);
  ASSERT_TRUE(vision::write_png(out + "/belief-9.png", cv::Mat3b(4, 4)));
  ASSERT_TRUE(vision::write_png(out + "/simulator-desired.png", cv::Mat3b(4, 4)));
  ASSERT_TRUE(write_run_report(out, run, candidates_, "unfurl-demo --seed 7", "simulator.md"));
  EXPECT_FALSE(std::filesystem::exists(out + "/belief-9.png"));
  EXPECT_TRUE(std::filesystem::exists(out + "/simulator-desired.png"));

  const std::string md = slurp(out + "/report.md");
  for (const char* picture :
       {"belief-1.png", "belief-2.png", "estimate.png", "plan.png", "unfurld-step-1-laid.png"}) {
    EXPECT_NE(md.find(cat("(", picture, ")")), std::string::npos) << picture << "\n" << md;
    const cv::Mat image = cv::imread(out + "/" + picture);
    EXPECT_FALSE(image.empty()) << picture;
  }
  EXPECT_EQ(md.find("belief-3.png"), std::string::npos) << md;
  // The failed step's error and the damaged record line are in the report, not dropped.
  EXPECT_NE(md.find("failed: step 1: the left arm cannot reach (1, 2, 3)"), std::string::npos)
      << md;
  EXPECT_NE(md.find("run-000001.jsonl:5: not a JSON object"), std::string::npos) << md;
  EXPECT_NE(md.find("[simulator.md](simulator.md)"), std::string::npos) << md;
  // Each step against the truth: its pair meant and the best fit, a missing truth as "-".
  EXPECT_NE(md.find("## Each step against the truth"), std::string::npos) << md;
  EXPECT_NE(md.find("| 1 | 1 | (7, 9) | 12.3 cm | (7, 12) | - |"), std::string::npos) << md;
  // The estimate is drawn: its picture holds the MAP's magenta marker and the truth's green one.
  const cv::Mat3b estimate = cv::imread(out + "/estimate.png");
  int magenta = 0, green = 0;
  for (const cv::Vec3b& px : cv::Mat_<cv::Vec3b>(estimate)) {
    if (px == cv::Vec3b(200, 40, 200)) ++magenta;
    if (px == cv::Vec3b(40, 160, 40)) ++green;
  }
  EXPECT_GT(magenta, 20);
  EXPECT_GT(green, 10);
}

TEST_F(RunReport, ARunThatNeverStartedSaysSo) {
  EndToEndRun run;
  run.garment_id = "hand_towel";
  run.result = "no run";
  run.dir = dir_ + "/run";
  const std::string out = dir_ + "/report";
  ASSERT_TRUE(write_run_report(out, run, candidates_, "unfurl-demo"));
  const std::string md = slurp(out + "/report.md");
  EXPECT_NE(md.find("no run started"), std::string::npos) << md;
  EXPECT_EQ(md.find("belief-1.png"), std::string::npos) << md;
}

}  // namespace
}  // namespace unfurl::eval
