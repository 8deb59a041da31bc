// Two arms carrying a garment: how far a joint-space move parts the tools, and the straight
// Cartesian way that does not.
#include "unfurl/robot/two_arm_motion.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test_model.hpp"
#include "unfurl/robot/reach.hpp"

namespace unfurl::robot {
namespace {

using testing::pr2;

TwoArmJoints reach_both(const RobotModel& model, const Eigen::Isometry3d& left,
                        const Eigen::Isometry3d& right) {
  const ReachAnswer l = check_reach(model, Side::left, left, nullptr);
  EXPECT_TRUE(l.reachable) << l.reason;
  const ReachAnswer r = check_reach(model, Side::right, right, &l.q);
  EXPECT_TRUE(r.reachable) << r.reason;
  return {l.q, r.q};
}

double tool_distance_m(const RobotModel& model, const TwoArmJoints& q) {
  return (model.tool_pose(Side::left, q.left).translation() -
          model.tool_pose(Side::right, q.right).translation())
      .norm();
}

// A hang held 0.27 m apart in front of the robot, to a place lower down and nearer with the
// grippers turned inwards and pitched down, the same distance apart.
struct Move {
  TwoArmJoints from, to;
};
Move hang_to_lower(const RobotModel& model) {
  const Eigen::Vector3d hang(0.60, 0, 1.30), lower(0.50, 0.0, 1.0);
  const Eigen::Vector3d half(0, 0.135, 0);
  return {reach_both(model, grasp_pose_sideways(hang + half, Side::left),
                     grasp_pose_sideways(hang - half, Side::right)),
          reach_both(model, grasp_pose_horizontal(lower + half, -0.6, 0.4),
                     grasp_pose_horizontal(lower - half, 0.6, 0.4))};
}

TEST(TwoArmMotion, AJointSpaceMoveCanPartTheToolsTheStraightWayDoesNot) {
  const RobotModel& model = pr2();
  const Move move = hang_to_lower(model);
  EXPECT_NEAR(tool_distance_m(model, move.from), 0.27, 1e-3);
  EXPECT_NEAR(tool_distance_m(model, move.to), 0.27, 1e-3);
  const double joint_excess_m = joint_path_separation_excess_m(model, move.from, move.to);
  // Measured 2026-12-24: 2.7 cm at the worst of 24 points.
  EXPECT_GT(joint_excess_m, 0.015);
  auto path = straight_two_arm_path(model, move.from, move.to, 0.05);
  ASSERT_TRUE(path) << path.error().message;
  ASSERT_GE(path->size(), 2u);
  EXPECT_EQ(path->back().left, move.to.left);
  EXPECT_EQ(path->back().right, move.to.right);
  // Every waypoint's tools on the straight lines, the same distance apart; between waypoints the
  // joint-space steps part them by far less than the whole move did.
  const Eigen::Vector3d l0 = model.tool_pose(Side::left, move.from.left).translation();
  const Eigen::Vector3d l1 = model.tool_pose(Side::left, move.to.left).translation();
  TwoArmJoints previous = move.from;
  double step_excess_m = 0;
  for (const TwoArmJoints& q : *path) {
    const Eigen::Vector3d at = model.tool_pose(Side::left, q.left).translation();
    const double s = (at - l0).dot(l1 - l0) / (l1 - l0).squaredNorm();
    EXPECT_LT((at - (l0 + s * (l1 - l0))).norm(), 1e-3);
    EXPECT_NEAR(tool_distance_m(model, q), 0.27, 2e-3);
    step_excess_m = std::max(step_excess_m, joint_path_separation_excess_m(model, previous, q));
    previous = q;
  }
  EXPECT_LT(step_excess_m, 0.003);
}

TEST(TwoArmMotion, StandingStillPartsNothing) {
  const RobotModel& model = pr2();
  const Move move = hang_to_lower(model);
  // Zero up to rounding: (1 − s)·d + s·d is d to within an ulp (5.6e-17 at -O1, the SAN build).
  EXPECT_LT(std::abs(joint_path_separation_excess_m(model, move.from, move.from)), 1e-12);
  auto path = straight_two_arm_path(model, move.from, move.from);
  ASSERT_TRUE(path);
  ASSERT_EQ(path->size(), 1u);
}

}  // namespace
}  // namespace unfurl::robot
