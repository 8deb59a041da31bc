// Statics of an arm: the efforts against a force on the tool by virtual work (through the
// forward kinematics, not the Jacobian), one joint by hand, and the force read back.
#include "unfurl/robot/tool_force.hpp"

#include <gtest/gtest.h>

#include "test_model.hpp"

namespace unfurl::robot {
namespace {

using testing::pr2;

TEST(ToolForce, HoldingEffortsDoTheWorkTheForceDoesOnEveryJoint) {
  const RobotModel& model = pr2();
  ArmJoints q = model.mid_range(Side::left);
  q[1] += 0.3;
  q[3] -= 0.4;
  const Eigen::Vector3d force_n(1.5, -2.0, -3.0);
  const ArmJoints efforts = holding_efforts_nm(model, Side::left, q, force_n);
  // Static balance by virtual work: a small turn dq of joint j moves the tool by dx, and the
  // motors' work τ_j·dq cancels the force's F·dx.
  const double dq = 1e-6;
  for (int j = 0; j < kArmDof; ++j) {
    ArmJoints plus = q, minus = q;
    plus[j] += dq;
    minus[j] -= dq;
    const Eigen::Vector3d dx = model.tool_pose(Side::left, plus).translation() -
                               model.tool_pose(Side::left, minus).translation();
    EXPECT_NEAR(efforts[j] * 2 * dq, -force_n.dot(dx), 1e-9) << "joint " << j;
  }
}

TEST(ToolForce, AWeightOnTheOutstretchedArmLoadsTheShoulderLiftByItsLever) {
  const RobotModel& model = pr2();
  const ArmJoints zero = ArmJoints::Zero();  // straight out in front
  const Eigen::Vector3d tool = model.tool_pose(Side::right, zero).translation();
  const Eigen::Vector3d lift_axis_at = model.link_poses(Side::right, zero)[1].translation();
  const double lever_m = tool.x() - lift_axis_at.x();
  ASSERT_GT(lever_m, 0.5);
  const ArmJoints efforts =
      holding_efforts_nm(model, Side::right, zero, Eigen::Vector3d(0, 0, -10.0));
  // Shoulder lift turns about +y: a positive turn lowers the hand, so the weight turns it that
  // way and the motor holds it with the opposite torque.
  EXPECT_NEAR(efforts[1], -10.0 * lever_m, 1e-9);
  EXPECT_NEAR(efforts[0], 0.0, 1e-9);  // the pan's axis is vertical: a weight does not turn it
}

TEST(ToolForce, TheForceReadsBackFromTheEfforts) {
  const RobotModel& model = pr2();
  ArmJoints q = model.mid_range(Side::right);
  q[3] -= 0.6;
  for (const Eigen::Vector3d& force_n : {Eigen::Vector3d(0, 0, -2.0), Eigen::Vector3d(4.0, 1.0, 0),
                                         Eigen::Vector3d(-0.5, 3.0, 1.0)}) {
    const ArmJoints efforts = holding_efforts_nm(model, Side::right, q, force_n);
    EXPECT_TRUE(tool_force_from_efforts_n(model, Side::right, q, efforts).isApprox(force_n, 1e-9))
        << force_n.transpose();
  }
  EXPECT_TRUE(tool_force_from_efforts_n(model, Side::right, q, ArmJoints::Zero()).isZero(0.0));
}

}  // namespace
}  // namespace unfurl::robot
