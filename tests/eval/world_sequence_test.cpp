#include "unfurl/eval/world_sequence.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "../support/test_support.hpp"
#include "unfurl/daemon/daemon_config.hpp"
#include "unfurl/estimate/observation.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"

namespace unfurl::eval {
namespace {

using testing_support::require;
using testing_support::source_dir;

// How far `target` lies off the camera's optical axis, in metres.
double off_axis_m(const vision::PinholeCamera& camera, const Eigen::Vector3d& target) {
  const Eigen::Vector3d axis = camera.world_from_camera.linear().col(2);
  const Eigen::Vector3d to = target - camera.centre_m();
  return (to - to.dot(axis) * axis).norm();
}

// The estimator is fitted where unfurld measures (unfurl-fit --hang unfurld): the world hangs the
// garment at unfurld.yaml's hang point with the base backed off, the head looks at the hang's
// look_at_m for the heights and at view_look_at_m for the two-point view, which spreads the
// lowest pair hang.view_sep apart (from the last height) at view_z_m.
TEST(WorldSequence, AtTheDaemonsHangTheWorldHangsAndTheHeadLooksWhereUnfurldDoes) {
  const auto config =
      require(daemon::load_daemon_config(source_dir() + "/firmware-config/unfurld.yaml"));
  const auto robot = require(robot::load_robot_model(source_dir() + "/firmware-config/pr2.yaml"));
  const auto calibration =
      require(vision::load_camera_calibration(source_dir() + "/firmware-config/camera.yaml"));
  WorldSequenceSettings settings = settings_at_daemon_hang(config.hang, robot);
  settings.lowest_point_regrasps = 1;
  const Eigen::Isometry3d base =
      robot.with_base_at(config.hang.base_travel_m, 0.0).base_footprint_in_world();
  const Eigen::Vector3d hang = base * config.hang.point_m;
  // The base backs off: the hang lies nearer the robot's start than the hang point's own x.
  EXPECT_NEAR(hang.x(),
              robot.base_footprint_in_world().translation().x() + config.hang.base_travel_m +
                  config.hang.point_m.x(),
              1e-9);

  const auto cameras = require(sequence_cameras(robot, calibration.stereo, settings));
  EXPECT_LT(off_axis_m(cameras.height, base * config.hang.look_at_m), 0.01);
  EXPECT_LT(off_axis_m(cameras.view, base * config.hang.view_look_at_m), 0.01);
  EXPECT_GT(off_axis_m(cameras.height, base * config.hang.view_look_at_m), 0.05);
  // The head moved back with the base: it stands over the backed-off base, ~0.6 m behind the
  // hang (at travel 0 it would be straight above it and could not look down that far).
  for (const auto* camera : {&cameras.height, &cameras.view}) {
    EXPECT_LT(camera->centre_m().x(), hang.x() - 0.4);
    EXPECT_GT(camera->centre_m().x(), base.translation().x() - 0.3);
  }

  const auto towel =
      require(garment::load_garment(source_dir() + "/garments/test/hand_towel.yaml"));
  const auto sequences = run_world_sequences(std::span(&towel, 1), 1, 5, cameras, settings, 1);
  ASSERT_EQ(sequences.size(), 1u);
  ASSERT_TRUE(sequences[0]) << sequences[0].error().message;
  const WorldSequence& sequence = *sequences[0];
  ASSERT_EQ(sequence.steps.size(), 3u);
  // The separation from the last height, as unfurld's (a height read by the world's camera here).
  EXPECT_GE(sequence.separation_m, config.hang.view_sep.min_m - 1e-9);
  EXPECT_LE(sequence.separation_m, config.hang.view_sep.max_m + 1e-9);
  EXPECT_NEAR(std::fmod(sequence.separation_m + 1e-9, config.hang.view_sep.step_m), 0.0, 1e-6);
  const ObservedStep& regrasp = sequence.steps[1];
  const int holder = regrasp.holding == estimate::Gripper::left ? 0 : 1;
  EXPECT_LT((regrasp.tool_poses[size_t(holder)].translation() - hang).norm(), 0.02);
  const ObservedStep& view = sequence.steps[2];
  for (const auto& tool : view.tool_poses) {
    EXPECT_NEAR(tool.translation().z(), config.hang.view_z_m, 0.02);
  }
  EXPECT_NEAR((view.tool_poses[0].translation() - view.tool_poses[1].translation()).norm(),
              sequence.separation_m, 0.02);
  // The left gripper on the robot's left (+y), as unfurld spreads.
  EXPECT_GT(view.tool_poses[0].translation().y(), view.tool_poses[1].translation().y());
  EXPECT_TRUE(sequence.view_camera.world_from_camera.isApprox(cameras.view.world_from_camera));
  EXPECT_FALSE(sequence.truth[2].held[0].empty());
  EXPECT_FALSE(sequence.truth[2].held[1].empty());

  // The heights are read by both eyes: the right camera 9 cm to the left camera's right, a right
  // frame for every height step and none for the view. The estimator's reading of the regrasp's
  // hang is the mean of the single-camera and the triangulated one, and within 0.15 m of the
  // world's truth (height_bench: sd 50 mm).
  const Eigen::Vector3d eyes = cameras.height_right.centre_m() - cameras.height.centre_m();
  EXPECT_NEAR(eyes.norm(), 0.09, 0.01);
  EXPECT_GT(eyes.dot(cameras.height.world_from_camera.linear().col(0)), 0.08);
  EXPECT_FALSE(sequence.steps[0].right_frame.empty());
  EXPECT_FALSE(regrasp.right_frame.empty());
  EXPECT_TRUE(view.right_frame.empty());
  const std::array<Eigen::Isometry3d, 1> other{regrasp.tool_poses[size_t(1 - holder)]};
  const auto reading = require(estimate::observe_height_reading(
      {sequence.camera, regrasp.frame, sequence.right_camera, regrasp.right_frame},
      regrasp.tool_poses[size_t(holder)], other));
  ASSERT_TRUE(reading.stereo_height_m);
  EXPECT_NEAR(reading.height_m(), 0.5 * (reading.single.height_m + *reading.stereo_height_m),
              1e-12);
  const world::GroundTruth& truth = sequence.truth[1];
  const double true_height_m = truth.gripper_position_m[size_t(holder)].z() - truth.cloth_min_m.z();
  EXPECT_NEAR(reading.height_m(), true_height_m, 0.15);
  // Without the right eye, the single camera's reading alone.
  const auto left_only =
      require(estimate::observe_height_reading({sequence.camera, regrasp.frame, std::nullopt, {}},
                                               regrasp.tool_poses[size_t(holder)], other));
  EXPECT_FALSE(left_only.stereo_height_m);
  EXPECT_NEAR(left_only.height_m(), reading.single.height_m, 1e-9);
}

TEST(WorldSequence, AnUnknownHangIsRefusedByName) {
  const auto settings =
      load_world_sequence_settings("on-the-floor", source_dir() + "/firmware-config/unfurld.yaml",
                                   source_dir() + "/firmware-config/pr2.yaml");
  ASSERT_FALSE(settings);
  EXPECT_NE(settings.error().message.find("'on-the-floor'"), std::string::npos);
  const auto missing = load_world_sequence_settings("unfurld", "/nonexistent/unfurld.yaml",
                                                    source_dir() + "/firmware-config/pr2.yaml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/unfurld.yaml"), std::string::npos);
}

}  // namespace
}  // namespace unfurl::eval
