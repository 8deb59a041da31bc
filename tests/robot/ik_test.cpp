// Inverse kinematics: round trips through forward kinematics from seeded random configurations,
// limits in every answer, determinism, and an unreachable pose.
#include "unfurl/robot/ik.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "test_model.hpp"

namespace unfurl::robot {
namespace {

using testing::pr2;

ArmJoints random_configuration(const RobotModel& model, Side side, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ArmJoints q;
  for (int i = 0; i < kArmDof; ++i) {
    const Joint& joint = model.arm(side).joints[i];
    q[i] = joint.limited() ? joint.lower_rad + unit(rng) * (joint.upper_rad - joint.lower_rad)
                           : (2 * unit(rng) - 1) * std::numbers::pi;
  }
  return q;
}

// Sample q within the limits, take its tool pose, solve from the solver's own seeds (never q),
// and compare the poses. The targets are reachable by construction, so a failure is the solver's.
TEST(Ik, RoundTripOverRandomReachablePoses) {
  const RobotModel& model = pr2();
  std::mt19937_64 rng(2011);
  int solved = 0, total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Side side = trial % 2 ? Side::left : Side::right;
    const ArmJoints truth = random_configuration(model, side, rng);
    const Eigen::Isometry3d target = model.tool_pose(side, truth);
    ++total;
    auto q = solve_ik(model, side, target);
    if (!q) continue;
    ++solved;
    SCOPED_TRACE(trial);
    EXPECT_TRUE(model.within_limits(side, *q));
    for (int i : {4, 6}) {  // continuous joints come back wrapped
      EXPECT_LE(std::abs((*q)[i]), std::numbers::pi + 1e-12);
    }
    const auto [position_m, orientation_rad] = tool_pose_error(model, side, *q, target);
    EXPECT_LT(position_m, 1e-3);
    EXPECT_LT(orientation_rad, 0.01);
  }
  std::printf("IK round trip: %d of %d random reachable poses solved\n", solved, total);
  EXPECT_GE(solved, total * 97 / 100);
}

TEST(Ik, AGuessNextToTheAnswerConvergesInAFewSteps) {
  const RobotModel& model = pr2();
  ArmJoints truth;
  truth << 0.5, 0.3, 1.0, -1.2, 0.4, -0.8, 0.2;
  const Eigen::Isometry3d target = model.tool_pose(Side::left, truth);
  ArmJoints guess = truth;
  guess.array() += 0.05;
  const IkAttempt attempt = solve_ik_from(model, Side::left, target, guess);
  EXPECT_TRUE(attempt.converged);
  EXPECT_LE(attempt.iterations, 10);
  EXPECT_LT(attempt.position_error_m, 1e-4);
}

TEST(Ik, SolutionsRespectLimitsEvenWhenAStartDoesNot) {
  const RobotModel& model = pr2();
  ArmJoints truth;
  truth << -0.4, 0.2, -1.0, -0.5, 0.0, -1.0, 0.0;
  const Eigen::Isometry3d target = model.tool_pose(Side::right, truth);
  ArmJoints wild = ArmJoints::Constant(5.0);  // far outside every revolute range
  auto q = solve_ik(model, Side::right, target, &wild);
  ASSERT_TRUE(q) << q.error().message;
  EXPECT_TRUE(model.within_limits(Side::right, *q));
  EXPECT_LT(tool_pose_error(model, Side::right, *q, target).first, 1e-3);
}

TEST(Ik, IdenticalCallsGiveIdenticalAnswers) {
  const RobotModel& model = pr2();
  ArmJoints truth;
  truth << 1.2, 0.8, 2.0, -1.7, 2.5, -1.5, -2.0;
  const Eigen::Isometry3d target = model.tool_pose(Side::left, truth);
  auto first = solve_ik(model, Side::left, target);
  auto second = solve_ik(model, Side::left, target);
  ASSERT_TRUE(first && second);
  EXPECT_EQ(*first, *second);
}

TEST(Ik, PoseTwoMetresAwayIsReportedUnreachable) {
  const RobotModel& model = pr2();
  Eigen::Isometry3d target = model.tool_pose(Side::left, ArmJoints::Zero());
  target.translation() += Eigen::Vector3d(2.0, 0, 0);
  auto q = solve_ik(model, Side::left, target);
  ASSERT_FALSE(q);
  EXPECT_NE(q.error().message.find("no IK solution for the left arm"), std::string::npos)
      << q.error().message;
  // Refused before any descent: 3.001 m from the shoulder, the arm's links sum to 1.001 m.
  EXPECT_NE(q.error().message.find("is 3.001 m from the shoulder, beyond the arm's reach of "
                                   "1.001 m"),
            std::string::npos)
      << q.error().message;
}

TEST(Ik, PoseWithinTheReachBoundButNotReachableFailsAfterTheDescents) {
  // 0.95 m straight ahead of the shoulder is within the links' 1.001 m, but pointing back at the
  // robot puts the wrist 0.18 m farther out, beyond the 0.821 m it can reach.
  const RobotModel& model = pr2();
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.linear() << 0, 0, -1, 0, 1, 0, 1, 0, 0;  // tool z = -x
  target.translation() = model.shoulder_position(Side::right) + Eigen::Vector3d(0.95, 0, 0);
  auto q = solve_ik(model, Side::right, target);
  ASSERT_FALSE(q);
  EXPECT_NE(q.error().message.find("the best of 16 starts ends"), std::string::npos)
      << q.error().message;
}

}  // namespace
}  // namespace unfurl::robot
