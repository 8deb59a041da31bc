#include "unfurl/eval/observation_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "../support/test_support.hpp"
#include "unfurl/core/atomic_file.hpp"

namespace unfurl::eval {
namespace {

using testing_support::require;

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  return dir;
}

ObservationSequence sample() {
  ObservationSequence s;
  s.garment_id = "hand_towel";
  s.seed = 42;
  s.camera.width = 64, s.camera.height = 48, s.camera.fx = 50, s.camera.fy = 51;
  s.camera.cx = 31.5, s.camera.cy = 23.5;
  s.camera.world_from_camera =
      Eigen::Translation3d(0.1, 0.2, 1.5) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY());
  s.view_camera = s.camera;
  s.view_camera->fx = 52;
  s.view_camera->world_from_camera =
      Eigen::Translation3d(0.1, 0.2, 1.5) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY());
  s.right_camera = s.camera;
  s.right_camera->world_from_camera.translation().y() -= 0.09;
  cv::RNG rng(3);
  for (StepKind kind : {StepKind::pick_up, StepKind::second_grasp_and_spread}) {
    ObservedStep step;
    step.kind = kind;
    step.holding = kind == StepKind::pick_up ? estimate::Gripper::left : estimate::Gripper::right;
    step.frame = cv::Mat3b(48, 64);
    rng.fill(step.frame, cv::RNG::UNIFORM, 0, 256);
    if (kind == StepKind::pick_up) {
      step.right_frame = cv::Mat3b(48, 64);
      rng.fill(step.right_frame, cv::RNG::UNIFORM, 0, 256);
    }
    step.tool_poses = {Eigen::Isometry3d(Eigen::Translation3d(0.5, 0.3, 1.3)),
                       Eigen::Isometry3d(Eigen::Translation3d(0.5, -0.3, 1.3) *
                                         Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitX()))};
    s.steps.push_back(step);
  }
  return s;
}

// Writes `good` with `from` replaced by `to` to `path` and reads it: the error, which it must give.
std::string error_reading_with(const std::string& path, const std::string& good,
                               const std::string& from, const std::string& to) {
  std::string text = good;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  EXPECT_TRUE(write_file_atomic(path, text));
  auto result = read_observations(path);
  EXPECT_FALSE(result) << "read with " << to;
  return result ? std::string() : result.error().message;
}

TEST(ObservationFile, ReadsBackWhatItWrote) {
  const auto dir = fresh_dir("unfurl-observations-test");
  const ObservationSequence written = sample();
  ASSERT_TRUE(write_observations(dir.string(), written));
  const auto read = require(read_observations((dir / "observations.json").string()));
  EXPECT_EQ(read.garment_id, "hand_towel");
  EXPECT_EQ(read.seed, 42u);
  EXPECT_EQ(read.camera.fy, 51);
  EXPECT_TRUE(read.camera.world_from_camera.isApprox(written.camera.world_from_camera, 1e-12));
  ASSERT_TRUE(read.view_camera);
  EXPECT_EQ(read.two_gripper_camera().fx, 52);
  EXPECT_TRUE(
      read.view_camera->world_from_camera.isApprox(written.view_camera->world_from_camera, 1e-12));
  ASSERT_EQ(read.steps.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(read.steps[k].kind, written.steps[k].kind);
    EXPECT_EQ(read.steps[k].holding, written.steps[k].holding);
    EXPECT_TRUE(read.steps[k].tool_poses[1].isApprox(written.steps[k].tool_poses[1], 1e-12));
    EXPECT_EQ(cv::norm(read.steps[k].frame, written.steps[k].frame, cv::NORM_INF), 0);  // PNG
  }
  // The heights' right eye: its camera, and the height step's frame (the view has none).
  ASSERT_TRUE(read.right_camera);
  EXPECT_TRUE(read.right_camera->world_from_camera.isApprox(written.right_camera->world_from_camera,
                                                            1e-12));
  ASSERT_FALSE(read.steps[0].right_frame.empty());
  EXPECT_EQ(cv::norm(read.steps[0].right_frame, written.steps[0].right_frame, cv::NORM_INF), 0);
  EXPECT_TRUE(read.steps[1].right_frame.empty());
  const auto frames = read.height_frames(read.steps[0]);
  ASSERT_TRUE(frames.right_camera);
  EXPECT_EQ(frames.right.size(), frames.left.size());
  std::filesystem::remove_all(dir);
}

TEST(ObservationFile, BadFilesNameTheFieldAndTheProblem) {
  const auto dir = fresh_dir("unfurl-observations-bad");
  ASSERT_TRUE(write_observations(dir.string(), sample()));
  const std::string path = (dir / "observations.json").string();
  const std::string good = require(read_file(path));
  const auto with = [&](const std::string& from, const std::string& to) {
    return error_reading_with(path, good, from, to);
  };
  EXPECT_NE(with("\"pick_up\"", "\"pick_down\"").find("steps[0].kind: 'pick_down'"),
            std::string::npos);
  EXPECT_NE(with("\"right\"", "\"middle\"").find("steps[1].holding"), std::string::npos);
  EXPECT_NE(with("step-1.png", "step-9.png").find("steps[1].frame: 'step-9.png'"),
            std::string::npos);
  EXPECT_NE(with("\"fx_px\": 50", "\"fx_px\": -50").find("camera: image size and focal"),
            std::string::npos);
  EXPECT_NE(with("\"fx_px\": 52", "\"fx_px\": -52").find("view_camera: image size and focal"),
            std::string::npos);
  EXPECT_NE(with("step-0-right.png", "step-7-right.png")
                .find("steps[0].right_frame: \"step-7-right.png\" is not a readable image"),
            std::string::npos);
  EXPECT_NE(with("\"frame\": \"step-1.png\"",
                 "\"frame\": \"step-1.png\", \"right_frame\": \"step-0-right.png\"")
                .find("steps[1].right_frame: the two-gripper view has no right frame"),
            std::string::npos);
  EXPECT_NE(with("unfurl-observations-1", "unfurl-observations-0").find("format"),
            std::string::npos);
  EXPECT_NE(with("{", "[").find("not valid JSON"), std::string::npos);
  EXPECT_FALSE(read_observations((dir / "missing.json").string()));
  std::filesystem::remove_all(dir);
}

TEST(ObservationFile, UnfurldsSequenceKeepsTheReleaseAndTheBelowHolderDepth) {
  const auto dir = fresh_dir("unfurl-observations-below-holder");
  ObservationSequence written = sample();
  ObservedStep release = written.steps[0];
  release.kind = StepKind::release_and_hang;
  ObservedStep below = written.steps[1];
  below.kind = StepKind::below_holder_grasp_and_spread;
  below.below_holder_depth_m = 0.27;
  written.steps.push_back(release);
  written.steps.push_back(below);
  ASSERT_TRUE(write_observations(dir.string(), written));
  const std::string path = (dir / "observations.json").string();
  const auto read = require(read_observations(path));
  ASSERT_EQ(read.steps.size(), 4u);
  EXPECT_EQ(read.steps[2].kind, StepKind::release_and_hang);
  EXPECT_FALSE(read.steps[2].right_frame.empty());  // a height, seen by both eyes
  EXPECT_EQ(read.steps[3].kind, StepKind::below_holder_grasp_and_spread);
  EXPECT_DOUBLE_EQ(read.steps[3].below_holder_depth_m, 0.27);
  EXPECT_TRUE(read.steps[3].right_frame.empty());
  // The below-holder view was seen by the view camera, whose frame size it must have.
  EXPECT_TRUE(is_two_gripper_view(read.steps[3].kind));

  const std::string good = require(read_file(path));
  const auto refused = [&](const std::string& from, const std::string& to) {
    return error_reading_with(path, good, from, to);
  };
  EXPECT_NE(refused("\"depth_m\": 0.27", "\"depth_m\": -0.27")
                .find("steps[3].depth_m: -0.27 (a depth below the holder"),
            std::string::npos);
  EXPECT_NE(refused("\"depth_m\": 0.27", "\"depth\": 0.27").find("steps[3].depth_m: missing"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(ObservationFile, ARightFrameWithoutARightCameraIsRefused) {
  const auto dir = fresh_dir("unfurl-observations-no-right-camera");
  ASSERT_TRUE(write_observations(dir.string(), sample()));
  const std::string path = (dir / "observations.json").string();
  auto doc = nlohmann::json::parse(require(read_file(path)));
  doc.erase("right_camera");
  ASSERT_TRUE(write_file_atomic(path, doc.dump()));
  auto read = read_observations(path);
  ASSERT_FALSE(read);
  EXPECT_NE(read.error().message.find("steps[0].right_frame: given, but the file has no "
                                      "right_camera"),
            std::string::npos)
      << read.error().message;
  std::filesystem::remove_all(dir);
}

TEST(ObservationFile, AFileWithoutAViewCameraSawTheViewWithItsCamera) {
  const auto dir = fresh_dir("unfurl-observations-one-camera");
  ASSERT_TRUE(write_observations(dir.string(), sample()));
  const std::string path = (dir / "observations.json").string();
  auto doc = nlohmann::json::parse(require(read_file(path)));
  ASSERT_TRUE(doc.contains("view_camera"));
  doc.erase("view_camera");
  ASSERT_TRUE(write_file_atomic(path, doc.dump()));
  const auto read = require(read_observations(path));
  EXPECT_FALSE(read.view_camera);
  EXPECT_EQ(read.two_gripper_camera().fx, 50);
  EXPECT_TRUE(
      read.two_gripper_camera().world_from_camera.isApprox(read.camera.world_from_camera, 1e-12));
  // A sequence without a second camera writes none: one camera saw everything.
  ObservationSequence one_camera = sample();
  one_camera.view_camera.reset();
  one_camera.right_camera.reset();
  ASSERT_TRUE(write_observations(dir.string(), one_camera));
  const auto written = nlohmann::json::parse(require(read_file(path)));
  EXPECT_FALSE(written.contains("view_camera"));
  // Nor a right eye: its heights replay from the left camera alone.
  EXPECT_FALSE(written.contains("right_camera"));
  EXPECT_FALSE(written["steps"][0].contains("right_frame"));
  const auto left_only = require(read_observations(path));
  EXPECT_FALSE(left_only.height_frames(left_only.steps[0]).right_camera);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace unfurl::eval
