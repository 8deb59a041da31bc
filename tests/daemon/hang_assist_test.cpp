// hang_assist_point against pr2.yaml's arms: the holder's move must make the point reachable for
// the free arm's approach from behind, as grasp_hang_point (garment_run_steps.cpp) tries it.
#include "unfurl/daemon/hang_assist.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "../support/test_support.hpp"
#include "unfurl/robot/reach.hpp"

namespace unfurl::daemon {
namespace {

using testing_support::require;
using testing_support::source_dir;

const Eigen::Vector3d kHangPoint(0.60, 0.0, 1.50);  // unfurld.yaml hang.point_m

robot::RobotModel robot_at_the_hang() {
  return require(robot::load_robot_model(source_dir() + "/firmware-config/pr2.yaml"))
      .with_base_at(-0.5, 0.0);  // unfurld.yaml hang.base_travel_m
}

// As grasp_hang_point approaches: level or pitched down, backed off 12, 8 or 4 cm.
bool approachable(const robot::RobotModel& robot, robot::Side side, const Eigen::Vector3d& point) {
  for (double pitch : {0.0, 0.4, 0.8}) {
    const Eigen::Isometry3d pose = robot::grasp_pose_sideways(point, side, pitch);
    for (double back_off_m : {0.12, 0.08, 0.04}) {
      Eigen::Isometry3d back = pose;
      back.translation() -= back_off_m * pose.linear().col(2);
      if (robot::check_reach(robot, side, back, nullptr).reachable) return true;
    }
  }
  return false;
}

TEST(HangAssist, TakesAHangWhoseLowestPointIsBehindTheHolderForwardWithinReach) {
  const robot::RobotModel robot = robot_at_the_hang();
  const Eigen::Vector3d holder = robot.base_footprint_in_world() * kHangPoint;
  // The e2e t-shirt's lowest point at seed 2 (world frame), 17 cm nearer the robot than the
  // holder: the left arm's elbow cannot fold enough for it.
  const Eigen::Vector3d low(-0.069, 0.045, 0.968);
  ASSERT_FALSE(approachable(robot, robot::Side::left, low));
  const auto first = hang_assist_point(robot, robot::Side::left, kHangPoint, low, 0);
  ASSERT_TRUE(first);
  EXPECT_GT(first->x(), holder.x() + 0.05);  // forward
  EXPECT_NEAR(first->y(), holder.y(), 1e-9);
  // The holder (the right arm) reaches its new place, and the point, moved with it, is reached.
  EXPECT_TRUE(robot::check_reach(robot, robot::Side::right,
                                 robot::grasp_pose_sideways(*first, robot::Side::right), nullptr)
                  .reachable);
  EXPECT_TRUE(approachable(robot, robot::Side::left, low + (*first - holder)));
  const auto second = hang_assist_point(robot, robot::Side::left, kHangPoint, low, 1);
  ASSERT_TRUE(second);
  EXPECT_GT(second->x(), first->x());
  EXPECT_TRUE(robot::check_reach(robot, robot::Side::right,
                                 robot::grasp_pose_sideways(*second, robot::Side::right), nullptr)
                  .reachable);
  EXPECT_FALSE(hang_assist_point(robot, robot::Side::left, kHangPoint, low, kHangAssists));
}

TEST(HangAssist, BringsAFarLowestPointTowardsTheFreeArmAndLeavesAReachableOneAlone) {
  const robot::RobotModel robot = robot_at_the_hang();
  const Eigen::Vector3d holder = robot.base_footprint_in_world() * kHangPoint;
  // A long hang's lowest point straight below the holder, ~1 m from the free shoulder.
  const Eigen::Vector3d far = holder - Eigen::Vector3d(0, 0, 0.95);
  ASSERT_GT((far - robot.shoulder_position(robot::Side::right)).norm(),
            kFarFromShoulder * robot.reach_bound_m(robot::Side::right));
  const auto towards_right = hang_assist_point(robot, robot::Side::right, kHangPoint, far, 0);
  ASSERT_TRUE(towards_right);
  EXPECT_LT(towards_right->y(), holder.y() - 0.05);  // the right arm's side
  EXPECT_GT(towards_right->z(), holder.z());
  const auto towards_left = hang_assist_point(robot, robot::Side::left, kHangPoint, far, 0);
  ASSERT_TRUE(towards_left);
  EXPECT_GT(towards_left->y(), holder.y() + 0.05);
  // 0.5 m below the holder, straight down: nothing to do.
  EXPECT_FALSE(hang_assist_point(robot, robot::Side::left, kHangPoint,
                                 holder - Eigen::Vector3d(0, 0, 0.5), 0));
}

}  // namespace
}  // namespace unfurl::daemon
