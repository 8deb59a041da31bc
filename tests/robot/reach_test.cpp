// Reach answers for grasps on and above the table of firmware-config/pr2.yaml (top at 0.72 m,
// front edge at x = 0.40): reachable ones with their margins, and each reason for refusal.
#include "unfurl/robot/reach.hpp"

#include <gtest/gtest.h>

#include "test_model.hpp"

namespace unfurl::robot {
namespace {

using testing::pr2;

void expect_solves(const RobotModel& model, Side side, const Eigen::Isometry3d& target,
                   const ReachAnswer& answer) {
  ASSERT_TRUE(answer.reachable) << answer.reason;
  EXPECT_EQ(answer.failure, ReachFailure::none);
  EXPECT_TRUE(model.within_limits(side, answer.q));
  const auto [position_m, orientation_rad] = tool_pose_error(model, side, answer.q, target);
  EXPECT_LT(position_m, 1e-3);
  EXPECT_LT(orientation_rad, 0.01);
  EXPECT_GE(answer.joint_limit_margin_rad, 0);
  EXPECT_DOUBLE_EQ(answer.joint_limit_margin_rad, model.joint_limit_margin_rad(side, answer.q));
  EXPECT_GT(answer.clearance_m, 0);
}

TEST(GraspPoses, FromAbovePointsDownAndClosesAtTheYaw) {
  const Eigen::Isometry3d pose = grasp_pose_from_above({0.5, 0.1, 0.73}, 0.3);
  EXPECT_TRUE(pose.linear().col(2).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE(pose.linear().col(0).isApprox(Eigen::Vector3d(std::cos(0.3), std::sin(0.3), 0)));
  EXPECT_NEAR(pose.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(pose.translation().isApprox(Eigen::Vector3d(0.5, 0.1, 0.73)));
}

TEST(GraspPoses, SidewaysApproachesHorizontallyAndInwards) {
  const Eigen::Isometry3d left = grasp_pose_sideways({0.6, 0, 1}, Side::left);
  const Eigen::Isometry3d right = grasp_pose_sideways({0.6, 0, 1}, Side::right);
  for (const auto* pose : {&left, &right}) {
    EXPECT_NEAR(pose->linear().col(2).z(), 0, 1e-12);  // horizontal approach
    EXPECT_GT(pose->linear().col(2).x(), 0.9);         // mostly forward
    EXPECT_NEAR(pose->linear().col(0).z(), 0, 1e-12);  // closing horizontally
    EXPECT_NEAR(pose->linear().determinant(), 1.0, 1e-12);
  }
  EXPECT_LT(left.linear().col(2).y(), 0);  // the left arm turns towards the midline
  EXPECT_GT(right.linear().col(2).y(), 0);
}

TEST(GraspPoses, PitchedSidewaysApproachesDownwardsAndStillClosesHorizontally) {
  const Eigen::Isometry3d flat = grasp_pose_sideways({0.6, 0, 0.5}, Side::right);
  const Eigen::Isometry3d pitched = grasp_pose_sideways({0.6, 0, 0.5}, Side::right, 0.8);
  EXPECT_NEAR(pitched.linear().col(2).z(), -std::sin(0.8), 1e-12);  // downwards
  EXPECT_TRUE(pitched.linear().col(0).isApprox(flat.linear().col(0), 1e-12));
  EXPECT_NEAR(pitched.linear().determinant(), 1.0, 1e-12);
  EXPECT_TRUE(pitched.translation().isApprox(flat.translation()));
  // A low point of a hang in front of the backed-off base (the daemon's), below the flat
  // approach's reach, is reachable pitched.
  const RobotModel back = pr2().with_base_travel(-0.5);
  const Eigen::Vector3d low(0.10, 0.05, 0.45);
  EXPECT_FALSE(
      check_reach(back, Side::right, grasp_pose_sideways(low, Side::right), nullptr).reachable);
  const ReachAnswer answer =
      check_reach(back, Side::right, grasp_pose_sideways(low, Side::right, 0.8), nullptr);
  expect_solves(back, Side::right, grasp_pose_sideways(low, Side::right, 0.8), answer);
}

TEST(Reach, TableGraspsInFrontOfEachArmAreReachable) {
  const RobotModel& model = pr2();
  const double top = model.table_top_z_m();
  for (Side side : {Side::left, Side::right}) {
    const double y = side == Side::left ? 0.15 : -0.15;
    for (double x : {0.45, 0.55, 0.65}) {
      SCOPED_TRACE(::testing::Message() << to_string(side) << " x " << x);
      const Eigen::Isometry3d target = grasp_pose_from_above({x, y, top + 0.005}, 0.0);
      const ReachAnswer answer = check_reach(model, side, target, nullptr);
      expect_solves(model, side, target, answer);
      // Finger tips 3 mm short of the tool point, the tool point 5 mm above the table.
      EXPECT_NEAR(answer.clearance_m, 0.008, 1e-3);
    }
  }
}

TEST(Reach, GraspInTheAirIsReachable) {
  const RobotModel& model = pr2();
  const Eigen::Isometry3d target = grasp_pose_sideways({0.6, 0.05, 1.0}, Side::left);
  const ReachAnswer answer = check_reach(model, Side::left, target, nullptr);
  expect_solves(model, Side::left, target, answer);
  EXPECT_GT(answer.clearance_m, 0.1);  // far above the table
}

TEST(Reach, PoseTwoMetresAwayHasNoIkSolution) {
  const RobotModel& model = pr2();
  const Eigen::Isometry3d target = grasp_pose_sideways({2.6, 0.2, 1.0}, Side::left);
  const ReachAnswer answer = check_reach(model, Side::left, target, nullptr);
  EXPECT_FALSE(answer.reachable);
  EXPECT_EQ(answer.failure, ReachFailure::no_ik_solution);
  EXPECT_NE(answer.reason.find("no IK solution"), std::string::npos) << answer.reason;
}

TEST(Reach, WristBeyondReachHasNoIkSolutionEvenPastTheLimits) {
  const RobotModel& model = pr2();
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.linear() << 0, 0, -1, 0, 1, 0, 1, 0, 0;  // pointing back at the robot
  target.translation() = model.shoulder_position(Side::left) + Eigen::Vector3d(0.95, 0, 0);
  const ReachAnswer answer = check_reach(model, Side::left, target, nullptr);
  EXPECT_FALSE(answer.reachable);
  EXPECT_EQ(answer.failure, ReachFailure::no_ik_solution) << answer.reason;
  EXPECT_NE(answer.reason.find("the best of 16 starts"), std::string::npos) << answer.reason;
}

TEST(Reach, BehindTheOtherShoulderIsOutOfJointLimits) {
  // Within the arm's length of the left shoulder, but behind the robot's right side: the shoulder
  // pan would have to turn past its limit.
  const RobotModel& model = pr2();
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.linear() << 0, 0, -1, 0, 1, 0, 1, 0, 0;  // approaching backwards (tool z = -x)
  target.translation() = Eigen::Vector3d(-0.4, -0.3, 1.0);
  const ReachAnswer answer = check_reach(model, Side::left, target, nullptr);
  EXPECT_FALSE(answer.reachable);
  EXPECT_EQ(answer.failure, ReachFailure::out_of_joint_limits) << answer.reason;
  EXPECT_NE(answer.reason.find("l_shoulder_pan_joint"), std::string::npos) << answer.reason;
  EXPECT_LT(answer.joint_limit_margin_rad, 0);
}

TEST(Reach, GraspBelowTheTableTopCollidesWithTheTable) {
  const RobotModel& model = pr2();
  const Eigen::Isometry3d target =
      grasp_pose_from_above({0.55, 0.15, model.table_top_z_m() - 0.05}, 0.0);
  const ReachAnswer answer = check_reach(model, Side::left, target, nullptr);
  EXPECT_FALSE(answer.reachable);
  EXPECT_EQ(answer.failure, ReachFailure::collides_with_table) << answer.reason;
  EXPECT_EQ(answer.colliding_link, "l_wrist_roll_link");  // the fingers
  // The finger tips reach 0.177 m along the approach, the tool point is 0.18: 47 mm deep.
  EXPECT_NEAR(answer.clearance_m, -0.047, 1e-3);
  EXPECT_NE(answer.reason.find("into the table"), std::string::npos) << answer.reason;
}

TEST(Reach, TheOtherArmInTheWayIsNamed) {
  const RobotModel& model = pr2();
  const Eigen::Vector3d point(0.6, 0.0, 1.0);
  const ReachAnswer right =
      check_reach(model, Side::right, grasp_pose_sideways(point, Side::right), nullptr);
  ASSERT_TRUE(right.reachable) << right.reason;

  // The right gripper already holds the point: the left one cannot get there too.
  const Eigen::Isometry3d target = grasp_pose_sideways(point, Side::left);
  const ReachAnswer blocked = check_reach(model, Side::left, target, &right.q);
  EXPECT_FALSE(blocked.reachable);
  EXPECT_EQ(blocked.failure, ReachFailure::collides_with_other_arm) << blocked.reason;
  EXPECT_EQ(blocked.colliding_link, "l_wrist_roll_link");
  EXPECT_EQ(blocked.other_link, "r_wrist_roll_link");
  EXPECT_LT(blocked.clearance_m, 0);

  // Without the other arm, or with it 15 cm lower and to the right, the same grasp is fine.
  expect_solves(model, Side::left, target, check_reach(model, Side::left, target, nullptr));
  const ReachAnswer lower = check_reach(
      model, Side::right, grasp_pose_sideways(point - Eigen::Vector3d(0, 0.15, 0.15), Side::right),
      nullptr);
  ASSERT_TRUE(lower.reachable) << lower.reason;
  const ReachAnswer beside = check_reach(model, Side::left, target, &lower.q);
  expect_solves(model, Side::left, target, beside);
}

TEST(Reach, ClearanceIsTheClosestCapsule) {
  const RobotModel& model = pr2();
  const Eigen::Isometry3d target = grasp_pose_sideways({0.6, 0.05, 1.0}, Side::left);
  const ReachAnswer answer = check_reach(model, Side::left, target, nullptr);
  ASSERT_TRUE(answer.reachable) << answer.reason;
  const ArmClearance clearance = arm_clearance(model, Side::left, answer.q, nullptr);
  EXPECT_DOUBLE_EQ(answer.clearance_m, clearance.table_m);
  EXPECT_TRUE(std::isinf(clearance.other_arm_m));
}

TEST(Reach, IdenticalCallsGiveIdenticalAnswers) {
  const RobotModel& model = pr2();
  const Eigen::Isometry3d target = grasp_pose_from_above({0.5, 0.2, 0.73}, 0.4);
  const ReachAnswer a = check_reach(model, Side::left, target, nullptr);
  const ReachAnswer b = check_reach(model, Side::left, target, nullptr);
  EXPECT_EQ(a.reachable, b.reachable);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.reason, b.reason);
}

}  // namespace
}  // namespace unfurl::robot
