// HangConfig::view_sep: the two-point view's separation follows the last one-gripper hang's
// height (the paper's §IV-C), within its range and on its steps; the shipped range is within both
// arms' reach where unfurld spreads (GarmentRunSteps::spread_and_view).
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "../support/test_support.hpp"
#include "unfurl/daemon/daemon_config.hpp"
#include "unfurl/robot/reach.hpp"

namespace unfurl::daemon {
namespace {

using testing_support::require;
using testing_support::source_dir;

TEST(ViewSeparation, FollowsTheHeightWithinItsRangeOnItsSteps) {
  const ViewSeparation view{.per_height = 0.8, .min_m = 0.30, .max_m = 0.60, .step_m = 0.05};
  EXPECT_NEAR(view.at_height_m(0.50), 0.40, 1e-12);
  EXPECT_NEAR(view.at_height_m(0.56), 0.40, 1e-12);    // 0.448 floored to the step below
  EXPECT_NEAR(view.at_height_m(0.5625), 0.45, 1e-12);  // 0.45 exactly stays on its step
  EXPECT_NEAR(view.at_height_m(0.75), 0.60, 1e-12);
  EXPECT_NEAR(view.at_height_m(1.20), 0.60, 1e-12);  // the arms' reach
  EXPECT_NEAR(view.at_height_m(0.10), 0.30, 1e-12);  // never nearer than min_m
  // Without steps the height's fraction itself; per_height 0, min_m at any height.
  EXPECT_NEAR((ViewSeparation{.per_height = 0.8, .min_m = 0.3, .max_m = 0.6, .step_m = 0})
                  .at_height_m(0.56),
              0.448, 1e-12);
  EXPECT_NEAR((ViewSeparation{.per_height = 0, .min_m = 0.3, .max_m = 0.6, .step_m = 0.05})
                  .at_height_m(0.9),
              0.30, 1e-12);
  // A step that does not divide min_m: still no nearer than min_m.
  EXPECT_NEAR((ViewSeparation{.per_height = 0.8, .min_m = 0.32, .max_m = 0.6, .step_m = 0.05})
                  .at_height_m(0.41),
              0.32, 1e-12);
}

// Where spread_and_view puts the tools: either side of the hang point across the head's line of
// sight (the base frame's y: the head looks along x at the hang), at view_z_m, tool horizontal.
TEST(ViewSeparation, TheShippedRangeIsWithinBothArmsReachAtTheView) {
  const DaemonConfig config =
      require(load_daemon_config(source_dir() + "/firmware-config/unfurld.yaml"));
  const HangConfig& hang = config.hang;
  const robot::RobotModel robot =
      require(robot::load_robot_model(source_dir() + "/firmware-config/pr2.yaml"))
          .with_base_at(hang.base_travel_m, 0.0);
  const Eigen::Isometry3d base = robot.base_footprint_in_world();
  EXPECT_GT(hang.view_sep.max_m, hang.view_sep.min_m);
  for (double separation_m : {hang.view_sep.min_m, hang.view_sep.max_m}) {
    Eigen::Vector3d centre = base * hang.point_m;
    centre.z() = hang.view_z_m;
    const Eigen::Vector3d across = base.linear() * Eigen::Vector3d::UnitY();
    for (robot::Side side : {robot::Side::left, robot::Side::right}) {
      const double sign = side == robot::Side::left ? 1.0 : -1.0;
      const Eigen::Vector3d at = centre + sign * separation_m / 2 * across;
      const robot::ReachAnswer reach =
          robot::check_reach(robot, side, robot::grasp_pose_sideways(at, side), nullptr);
      EXPECT_TRUE(reach.reachable)
          << separation_m << " m apart, " << robot::to_string(side) << " arm: " << reach.reason;
    }
  }
  // The check can fail: 2 m apart is beyond the left arm (1 m apart is not: the range's top is
  // where the head camera's image still holds both grippers).
  Eigen::Vector3d far = base * hang.point_m;
  far.z() = hang.view_z_m;
  far += 1.0 * (base.linear() * Eigen::Vector3d::UnitY());
  EXPECT_FALSE(robot::check_reach(robot, robot::Side::left,
                                  robot::grasp_pose_sideways(far, robot::Side::left), nullptr)
                   .reachable);
}

}  // namespace
}  // namespace unfurl::daemon
