// The PR2 as unfurl models it (issue #3 §2): two 7-DOF arms and the pan/tilt head with its
// stereo pair on a fixed torso height, the table, and a capsule model of every arm link, loaded
// from firmware-config/pr2.yaml (frames, units and the numbers' sources are documented there).
//
// Frames: world = base_footprint where the base stood at start-up (x forward, y left, z up; the
// table stays put in it when the base travels), metres and radians. The tool frame
// sits between the finger tips; its z is the approach direction and its x the closing direction.
//
// Contract: a RobotModel from load_robot_model / parse_robot_model is valid — every joint has a
// unit axis, revolute joints have finite lower <= upper limits, continuous joints have none,
// velocities are positive, capsule radii non-negative, the table's size positive. Every failure
// is an Error that names the file, the field and the value.
//
// Example:
//   auto model = load_robot_model("firmware-config/pr2.yaml");
//   if (!model) { log::error(model.error().message); return 1; }
//   Eigen::Isometry3d tool = model->tool_pose(Side::left, q);
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"

namespace unfurl::robot {

enum class Side { left, right };
enum class StereoEye { left, right };
enum class JointType { revolute, continuous };

constexpr int kArmDof = 7;
using ArmJoints = Eigen::Matrix<double, kArmDof, 1>;

const char* to_string(Side side);
inline Side other_side(Side side) {
  return side == Side::left ? Side::right : Side::left;
}

// A segment with a radius; `a_m`, `b_m` in whatever frame the owner says.
struct Capsule {
  double radius_m = 0;
  Eigen::Vector3d a_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_m = Eigen::Vector3d::Zero();
};

// An oriented box: `pose` maps box coordinates (centred, axis-aligned) to the world.
struct OrientedBox {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();
};

struct Joint {
  std::string name;
  JointType type = JointType::revolute;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();     // parent link -> joint at q = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();              // unit, in the joint frame
  double lower_rad = -std::numeric_limits<double>::infinity();  // ±inf when continuous
  double upper_rad = std::numeric_limits<double>::infinity();
  double velocity_rad_s = 0;
  std::vector<Capsule> capsules;  // the child link's collision geometry, in the link frame

  bool limited() const { return type == JointType::revolute; }
  // The child link frame in the parent link frame at angle q.
  Eigen::Isometry3d transform(double q_rad) const;
};

struct ArmModel {
  Side side = Side::left;
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();  // torso_lift_link -> chain root
  std::array<Joint, kArmDof> joints;
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();  // last link -> tool frame
};

struct HeadModel {
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();  // torso_lift_link -> pan parent
  Joint pan;
  Joint tilt;
  std::array<Eigen::Isometry3d, 2> optical_in_tilt;  // indexed by StereoEye
};

struct RobotModel {
  std::string source;  // the file it came from, for messages
  Eigen::Isometry3d base_in_world = Eigen::Isometry3d::Identity();  // where the base starts
  // The base drives straight along its own x axis (hw::kBaseTravelNode): base_travel_m from where
  // it started, within base_travel_limits_m ({0, 0} when pr2.yaml gives none: a fixed base).
  double base_travel_m = 0;
  std::array<double, 2> base_travel_limits_m = {0, 0};
  // ... and sideways along its own y axis (hw::kBaseLateralNode; the PR2's base is holonomic),
  // base_lateral_m from where it started, within base_lateral_limits_m ({0, 0}: it does not).
  double base_lateral_m = 0;
  std::array<double, 2> base_lateral_limits_m = {0, 0};
  double base_travel_speed_m_s = 0.3;                                      // either way
  Eigen::Isometry3d torso_origin_in_base = Eigen::Isometry3d::Identity();  // at zero lift
  double torso_lift_m = 0;
  std::array<double, 2> torso_lift_limits_m = {0, 0};
  OrientedBox table;
  std::array<ArmModel, 2> arms;  // indexed by Side
  HeadModel head;

  const ArmModel& arm(Side side) const { return arms[static_cast<int>(side)]; }
  Eigen::Isometry3d base_footprint_in_world() const;  // base_in_world moved by travel, lateral
  // The same robot with its base `travel_m` along x from where it started (within the limits).
  RobotModel with_base_travel(double travel_m) const;
  // ... `lateral_m` along y as well (within the limits).
  RobotModel with_base_at(double travel_m, double lateral_m) const;
  Eigen::Isometry3d torso_in_world() const;
  double table_top_z_m() const;

  // Forward kinematics. link_poses[i] is the world pose of joint i's child link.
  std::array<Eigen::Isometry3d, kArmDof> link_poses(Side side, const ArmJoints& q) const;
  Eigen::Isometry3d tool_pose(Side side, const ArmJoints& q) const;
  // The geometric Jacobian of the tool frame in the world frame: rows 0-2 linear velocity of the
  // tool origin, rows 3-5 angular velocity, per unit joint velocity.
  Eigen::Matrix<double, 6, kArmDof> tool_jacobian(Side side, const ArmJoints& q) const;
  // Every capsule of the arm in world coordinates, with the index of the joint whose link owns it.
  struct WorldCapsule {
    int link = 0;
    Capsule capsule;
  };
  std::vector<WorldCapsule> arm_capsules(Side side, const ArmJoints& q) const;

  // The shoulder: the first joint's origin in the world (it does not move with the arm's joints).
  Eigen::Vector3d shoulder_position(Side side) const;
  // No configuration puts the tool origin farther than this from shoulder_position (the sum of the
  // link offsets after the first joint and the tool's): a cheap test for hopeless targets.
  double reach_bound_m(Side side) const;

  // The optical frame of one head camera (OpenCV: z out of the lens, x right, y down) in the
  // world for the given head angles. Angles are not clamped; see head_angles_within_limits.
  Eigen::Isometry3d head_camera_pose(double pan_rad, double tilt_rad, StereoEye eye) const;
  bool head_angles_within_limits(double pan_rad, double tilt_rad) const;
  // Pan and tilt that put `point` (world) on the optical axis of `eye`, within the head's limits;
  // an Error when it cannot be centred (outside the pan or tilt range, or on the pan axis).
  struct HeadAngles {
    double pan_rad = 0;
    double tilt_rad = 0;
  };
  Result<HeadAngles> head_angles_to_look_at(const Eigen::Vector3d& point, StereoEye eye) const;

  // True when every revolute joint is within [lower - tolerance, upper + tolerance].
  bool within_limits(Side side, const ArmJoints& q, double tolerance_rad = 1e-9) const;
  // The smallest distance of a revolute joint to one of its limits (negative when outside).
  double joint_limit_margin_rad(Side side, const ArmJoints& q) const;
  // Revolute joints clamped into their limits, continuous ones wrapped into (-pi, pi].
  ArmJoints project_to_limits(Side side, const ArmJoints& q) const;
  // The middle of every revolute range, 0 for continuous joints.
  ArmJoints mid_range(Side side) const;
  // `q` with each continuous joint turned by whole turns to lie within pi of `reference` (the
  // same pose; a joint-space move from `reference` then does not wind a wrist round).
  ArmJoints nearest_turn(Side side, const ArmJoints& q, const ArmJoints& reference) const;
};

Result<RobotModel> load_robot_model(const std::string& path);
// Parses a document; `source` names it in every message.
Result<RobotModel> parse_robot_model(const std::string& yaml_text, const std::string& source);

}  // namespace unfurl::robot
