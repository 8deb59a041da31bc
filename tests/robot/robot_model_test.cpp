// The PR2 model: the shipped file's geometry checked against the URDF numbers by hand, the
// Jacobian against finite differences, head cameras, and refusals of bad files.
#include "unfurl/robot/robot_model.hpp"

#include <gtest/gtest.h>

#include <random>

#include "test_model.hpp"
#include "unfurl/core/atomic_file.hpp"

namespace unfurl::robot {
namespace {

using testing::pr2;

constexpr double kShoulderZ = 0.790675 + 0.30;  // torso_lift_link at 0.30 m lift

TEST(Pr2Model, ShouldersSitWhereTheUrdfPutsThem) {
  const RobotModel& model = pr2();
  const ArmJoints zero = ArmJoints::Zero();
  EXPECT_TRUE(model.link_poses(Side::left, zero)[0].translation().isApprox(
      Eigen::Vector3d(-0.05, 0.188, kShoulderZ), 1e-12));
  EXPECT_TRUE(model.link_poses(Side::right, zero)[0].translation().isApprox(
      Eigen::Vector3d(-0.05, -0.188, kShoulderZ), 1e-12));
  EXPECT_NEAR(model.table_top_z_m(), 0.72, 1e-12);
}

TEST(Pr2Model, TheBaseTravelsBackAndTheTableStaysPut) {
  const RobotModel& model = pr2();
  EXPECT_EQ(model.base_travel_limits_m[0], -0.8);
  EXPECT_EQ(model.base_travel_limits_m[1], 0.0);
  const RobotModel back = model.with_base_travel(-0.5);
  const ArmJoints q = model.mid_range(Side::right);
  EXPECT_TRUE(
      back.tool_pose(Side::right, q)
          .translation()
          .isApprox(model.tool_pose(Side::right, q).translation() + Eigen::Vector3d(-0.5, 0, 0),
                    1e-12));
  EXPECT_TRUE(back.shoulder_position(Side::left)
                  .isApprox(Eigen::Vector3d(-0.55, 0.188, kShoulderZ), 1e-12));
  EXPECT_TRUE(back.head_camera_pose(0.1, 0.4, StereoEye::left)
                  .translation()
                  .isApprox(model.head_camera_pose(0.1, 0.4, StereoEye::left).translation() +
                                Eigen::Vector3d(-0.5, 0, 0),
                            1e-12));
  EXPECT_TRUE(back.table.pose.isApprox(model.table.pose));
}

TEST(Pr2Model, TheBaseDrivesSidewaysAndTheTableStaysPut) {
  const RobotModel& model = pr2();
  EXPECT_EQ(model.base_lateral_limits_m[0], -0.9);
  EXPECT_EQ(model.base_lateral_limits_m[1], 0.9);
  const RobotModel moved = model.with_base_at(-0.3, 0.6);
  const ArmJoints q = model.mid_range(Side::left);
  EXPECT_TRUE(
      moved.tool_pose(Side::left, q)
          .translation()
          .isApprox(model.tool_pose(Side::left, q).translation() + Eigen::Vector3d(-0.3, 0.6, 0),
                    1e-12));
  EXPECT_TRUE(moved.shoulder_position(Side::right)
                  .isApprox(Eigen::Vector3d(-0.35, 0.6 - 0.188, kShoulderZ), 1e-12));
  EXPECT_TRUE(moved.table.pose.isApprox(model.table.pose));
  // with_base_travel keeps the sideways offset.
  EXPECT_EQ(moved.with_base_travel(0.0).base_lateral_m, 0.6);
}

TEST(Pr2Model, StraightArmPointsTheToolForward) {
  // At q = 0 the arm is straight along x: 0.1 + 0.4 + 0.321 + 0.18 m in front of the shoulder,
  // approaching forward (tool z = world x) and closing along y.
  const RobotModel& model = pr2();
  const Eigen::Isometry3d tool = model.tool_pose(Side::left, ArmJoints::Zero());
  EXPECT_TRUE(
      tool.translation().isApprox(Eigen::Vector3d(-0.05 + 1.001, 0.188, kShoulderZ), 1e-12));
  EXPECT_TRUE(tool.linear().col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE(tool.linear().col(0).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

TEST(Pr2Model, ElbowAndShoulderTurnTheWayTheAxesSay) {
  const RobotModel& model = pr2();
  ArmJoints q = ArmJoints::Zero();
  q[1] = 1.0;  // shoulder lift: positive y rotation pitches the arm down
  EXPECT_LT(model.tool_pose(Side::right, q).translation().z(), kShoulderZ - 0.5);
  q = ArmJoints::Zero();
  q[0] = -1.0;  // right shoulder pan: negative z rotation swings the arm outwards (-y)
  EXPECT_LT(model.tool_pose(Side::right, q).translation().y(), -0.188 - 0.5);
}

TEST(Pr2Model, JacobianMatchesFiniteDifferences) {
  const RobotModel& model = pr2();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  for (int trial = 0; trial < 20; ++trial) {
    ArmJoints q;
    for (int i = 0; i < kArmDof; ++i) q[i] = angle(rng);
    const Side side = trial % 2 ? Side::left : Side::right;
    const auto jacobian = model.tool_jacobian(side, q);
    constexpr double h = 1e-6;
    for (int i = 0; i < kArmDof; ++i) {
      ArmJoints plus = q, minus = q;
      plus[i] += h;
      minus[i] -= h;
      const Eigen::Isometry3d a = model.tool_pose(side, plus), b = model.tool_pose(side, minus);
      const Eigen::Vector3d linear = (a.translation() - b.translation()) / (2 * h);
      const Eigen::AngleAxisd turn(a.linear() * b.linear().transpose());
      const Eigen::Vector3d angular = turn.angle() * turn.axis() / (2 * h);
      EXPECT_LT((jacobian.block<3, 1>(0, i) - linear).norm(), 1e-6) << "joint " << i;
      EXPECT_LT((jacobian.block<3, 1>(3, i) - angular).norm(), 1e-6) << "joint " << i;
    }
  }
}

TEST(Pr2Model, LimitsAndContinuousJoints) {
  const RobotModel& model = pr2();
  const ArmModel& left = model.arm(Side::left);
  EXPECT_EQ(left.joints[4].type, JointType::continuous);  // forearm roll
  EXPECT_EQ(left.joints[6].type, JointType::continuous);  // wrist roll
  EXPECT_NEAR(left.joints[0].upper_rad, 2.2853981634, 1e-9);
  EXPECT_NEAR(model.arm(Side::right).joints[0].lower_rad, -2.2853981634, 1e-9);
  ArmJoints q = ArmJoints::Zero();
  q[3] = 0.3;  // elbow flex bends only one way (upper limit 0)
  q[4] = 7.0;  // continuous: no limit
  EXPECT_FALSE(model.within_limits(Side::left, q));
  const ArmJoints projected = model.project_to_limits(Side::left, q);
  EXPECT_TRUE(model.within_limits(Side::left, projected));
  EXPECT_DOUBLE_EQ(projected[3], 0.0);
  EXPECT_NEAR(projected[4], 7.0 - 2 * M_PI, 1e-12);
  EXPECT_NEAR(model.joint_limit_margin_rad(Side::left, q), -0.3, 1e-12);
}

TEST(Pr2Model, HeadCamerasLookForwardAndFollowPanAndTilt) {
  const RobotModel& model = pr2();
  const Eigen::Isometry3d left = model.head_camera_pose(0, 0, StereoEye::left);
  const Eigen::Isometry3d right = model.head_camera_pose(0, 0, StereoEye::right);
  // Optical frame: z out of the lens (forward), x to the image's right (-y), y down.
  EXPECT_TRUE(left.linear().col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE(left.linear().col(0).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(left.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE(left.translation().isApprox(
      Eigen::Vector3d(-0.05 - 0.01707 + 0.068 + 0.0682, 0.075, kShoulderZ + 0.38145 + 0.1481),
      1e-12));
  // The right eye is 0.09 m along the left eye's image x axis.
  EXPECT_TRUE(
      (right.translation() - left.translation()).isApprox(0.09 * left.linear().col(0), 1e-12));

  const Eigen::Isometry3d down = model.head_camera_pose(0, 0.8, StereoEye::left);
  EXPECT_NEAR(down.linear().col(2).z(), -std::sin(0.8), 1e-12);  // positive tilt looks down
  const Eigen::Isometry3d turned = model.head_camera_pose(0.5, 0, StereoEye::left);
  EXPECT_NEAR(turned.linear().col(2).y(), std::sin(0.5), 1e-12);  // positive pan looks left
  EXPECT_TRUE(model.head_angles_within_limits(0.5, 0.8));
  EXPECT_FALSE(model.head_angles_within_limits(0, 1.5));
}

TEST(Pr2Model, HeadLooksAtTheTableAndTheHangingCloth) {
  const RobotModel& model = pr2();
  for (const Eigen::Vector3d& point : {Eigen::Vector3d(0.6, 0.0, 0.72),  // the table
                                       Eigen::Vector3d(0.5, -0.2, 1.1),  // a held garment
                                       Eigen::Vector3d(0.4, 0.5, 0.9)}) {
    for (StereoEye eye : {StereoEye::left, StereoEye::right}) {
      auto angles = model.head_angles_to_look_at(point, eye);
      ASSERT_TRUE(angles) << angles.error().message;
      const Eigen::Vector3d local =
          model.head_camera_pose(angles->pan_rad, angles->tilt_rad, eye).inverse() * point;
      EXPECT_GT(local.z(), 0);
      EXPECT_LT(local.head<2>().norm() / local.z(), 1e-6);  // on the optical axis
    }
  }
  auto table = model.head_angles_to_look_at({0.6, 0.0, 0.72}, StereoEye::left);
  ASSERT_TRUE(table);
  EXPECT_GT(table->tilt_rad, 0.5);  // well down
  // Just in front of the base, low down: more than the tilt's 1.396 rad.
  auto below = model.head_angles_to_look_at({0.05, 0.0, 0.2}, StereoEye::left);
  ASSERT_FALSE(below);
  EXPECT_NE(below.error().message.find("tilt [-0.471238, 1.39626]"), std::string::npos)
      << below.error().message;
}

TEST(Pr2Model, CapsulesFollowTheLinks) {
  const RobotModel& model = pr2();
  const auto capsules = model.arm_capsules(Side::left, ArmJoints::Zero());
  ASSERT_EQ(capsules.size(), 8u);  // one per link, two on the gripper
  // The finger capsule ends 15 mm behind the tool point, its tip 3 mm short of it.
  const auto& fingers = capsules.back();
  EXPECT_EQ(fingers.link, 6);
  const Eigen::Vector3d tool = model.tool_pose(Side::left, ArmJoints::Zero()).translation();
  EXPECT_NEAR((tool - fingers.capsule.b_m).norm(), 0.015, 1e-12);
}

// --- bad files ---------------------------------------------------------------------------------

std::string shipped_text() {
  auto text = read_file(testing::pr2_yaml_path());
  EXPECT_TRUE(text) << text.error().message;
  return text ? *text : "";
}

// The shipped text with the first `from` replaced by `to`.
std::string edited(const std::string& from, const std::string& to) {
  std::string text = shipped_text();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string error_of(const std::string& text) {
  auto model = parse_robot_model(text, "bad/pr2.yaml");
  EXPECT_FALSE(model) << "accepted";
  return model ? "" : model.error().message;
}

TEST(Pr2ModelErrors, ShippedFileParses) {
  auto model = parse_robot_model(shipped_text(), "pr2.yaml");
  ASSERT_TRUE(model) << model.error().message;
}

TEST(Pr2ModelErrors, MissingFileNamesThePath) {
  auto model = load_robot_model("/nonexistent/pr2.yaml");
  ASSERT_FALSE(model);
  EXPECT_NE(model.error().message.find("/nonexistent/pr2.yaml"), std::string::npos);
}

TEST(Pr2ModelErrors, MissingJoint) {
  std::string text = shipped_text();
  const auto from = text.find("      - name: l_elbow_flex_joint");
  const auto to = text.find("      - name: l_forearm_roll_joint");
  ASSERT_LT(from, to);
  text.erase(from, to - from);
  const std::string message = error_of(text);
  EXPECT_NE(message.find("bad/pr2.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("arms.left.joints: expected a list of 7 joints"), std::string::npos)
      << message;
  EXPECT_NE(message.find("got a list of 6"), std::string::npos) << message;
}

TEST(Pr2ModelErrors, JointGivenTwice) {
  const std::string message =
      error_of(edited("- name: r_elbow_flex_joint", "- name: r_shoulder_lift_joint"));
  EXPECT_NE(message.find("arms.right.joints[3].name: 'r_shoulder_lift_joint' given twice"),
            std::string::npos)
      << message;
}

TEST(Pr2ModelErrors, BadAxis) {
  const std::string message = error_of(edited("axis: [0, 1, 0]\n        limits_rad: [-0.5236",
                                              "axis: [0, 2, 0]\n        limits_rad: [-0.5236"));
  EXPECT_NE(message.find("arms.left.joints[1].axis: must be a unit vector, got [0, 2, 0]"),
            std::string::npos)
      << message;
}

TEST(Pr2ModelErrors, LowerLimitAboveUpper) {
  const std::string message =
      error_of(edited("limits_rad: [-2.3213, 0.0]", "limits_rad: [0.5, -0.5]"));
  EXPECT_NE(message.find("arms.left.joints[3].limits_rad: lower limit 0.5 is above upper "
                         "limit -0.5"),
            std::string::npos)
      << message;
  // The line of the offending value is named: the elbow's limits in the shipped file.
  const std::string text = shipped_text();
  const auto at = text.find("limits_rad: [-2.3213, 0.0]");
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
  EXPECT_NE(message.find("bad/pr2.yaml:" + std::to_string(line) + ":"), std::string::npos)
      << message;
}

TEST(Pr2ModelErrors, LimitsInDegrees) {
  const std::string message =
      error_of(edited("limits_rad: [-2.094, 0.0]", "limits_rad: [-120, 0.0]"));
  EXPECT_NE(message.find("arms.left.joints[5].limits_rad: limits must lie in [-2pi, 2pi] rad"),
            std::string::npos)
      << message;
}

TEST(Pr2ModelErrors, ContinuousJointWithLimits) {
  const std::string message =
      error_of(edited("type: continuous\n        origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\n        "
                      "axis: [1, 0, 0]\n",
                      "type: continuous\n        origin: {xyz: [0, 0, 0], rpy: [0, 0, 0]}\n        "
                      "axis: [1, 0, 0]\n"
                      "        limits_rad: [-3, 3]\n"));
  EXPECT_NE(message.find("arms.left.joints[4].limits_rad: a continuous joint has no position "
                         "limits"),
            std::string::npos)
      << message;
}

TEST(Pr2ModelErrors, UnknownJointType) {
  const std::string message = error_of(edited("type: revolute", "type: prismatic"));
  EXPECT_NE(message.find("arms.left.joints[0].type: expected revolute or continuous, got "
                         "'prismatic'"),
            std::string::npos)
      << message;
}

TEST(Pr2ModelErrors, NotANumber) {
  const std::string message = error_of(edited("velocity_rad_s: 3.3", "velocity_rad_s: fast"));
  EXPECT_NE(message.find("arms.left.joints[3].velocity_rad_s: expected a finite number, got "
                         "'fast'"),
            std::string::npos)
      << message;
}

TEST(Pr2ModelErrors, MisspeltField) {
  const std::string message = error_of(edited("velocity_rad_s: 3.3", "velocity: 3.3"));
  EXPECT_NE(message.find("arms.left.joints[3].velocity: unknown field"), std::string::npos)
      << message;
}

TEST(Pr2ModelErrors, TorsoLiftOutsideItsRange) {
  const std::string message = error_of(edited("lift_m: 0.30", "lift_m: 0.5"));
  EXPECT_NE(message.find("torso.lift_m: 0.5 is outside lift_limits_m [0, 0.31]"), std::string::npos)
      << message;
}

TEST(Pr2ModelErrors, BaseTravelMustStartAtZero) {
  std::string message =
      error_of(edited("travel_limits_m: [-0.8, 0.0]", "travel_limits_m: [0.2, 0.5]"));
  EXPECT_NE(message.find("base.travel_limits_m: must contain 0"), std::string::npos) << message;
  message = error_of(edited("lateral_limits_m: [-0.9, 0.9]", "lateral_limits_m: [0.1, 0.9]"));
  EXPECT_NE(message.find("base.lateral_limits_m: must contain 0"), std::string::npos) << message;
  const std::string speed = error_of(edited("travel_speed_m_s: 0.3", "travel_speed_m_s: -1"));
  EXPECT_NE(speed.find("base.travel_speed_m_s: must be in (0, 2] m/s, got -1"), std::string::npos)
      << speed;
}

TEST(Pr2ModelErrors, TableWithoutSize) {
  const std::string message = error_of(edited("  size_m: [0.80, 1.20, 0.72]\n", ""));
  EXPECT_NE(message.find("table.size_m: missing"), std::string::npos) << message;
}

TEST(Pr2ModelErrors, NegativeCapsuleRadius) {
  const std::string message = error_of(edited("radius_m: 0.09", "radius_m: -0.09"));
  EXPECT_NE(message.find("arms.left.joints[1].capsules[0].radius_m: must be a radius in [0, 1] m, "
                         "got -0.09"),
            std::string::npos)
      << message;
}

TEST(Pr2ModelErrors, BrokenYaml) {
  const std::string message = error_of("format: [unclosed\n");
  EXPECT_NE(message.find("bad/pr2.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("not valid YAML"), std::string::npos) << message;
}

TEST(Pr2ModelErrors, WrongFormatTag) {
  const std::string message = error_of(edited("format: unfurl-robot-1", "format: urdf"));
  EXPECT_NE(message.find("format: expected unfurl-robot-1, got 'urdf'"), std::string::npos)
      << message;
}

}  // namespace
}  // namespace unfurl::robot
