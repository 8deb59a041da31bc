#include "unfurl/robot/robot_model.hpp"

#include <yaml-cpp/yaml.h>

#include <cassert>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <set>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/core/yaml_reader.hpp"

namespace unfurl::robot {

const char* to_string(Side side) {
  return side == Side::left ? "left" : "right";
}

Eigen::Isometry3d Joint::transform(double q_rad) const {
  return origin * Eigen::AngleAxisd(q_rad, axis);
}

namespace {

constexpr double kPi = std::numbers::pi;

// Reads one document into typed values; every error carries "file:LINE: field: ...".
class Reader : public YamlReader {
 public:
  using YamlReader::YamlReader;

  // {xyz: [...], rpy: [...]} with URDF's fixed-axis roll-pitch-yaw.
  Result<Eigen::Isometry3d> pose(const YAML::Node& node, const std::string& field) const {
    if (auto status = known_keys(node, field, {"xyz", "rpy"}); !status) return status.error();
    auto xyz_node = child(node, field, "xyz");
    if (!xyz_node) return xyz_node.error();
    auto xyz = vector3(*xyz_node, field + ".xyz");
    if (!xyz) return xyz.error();
    auto rpy_node = child(node, field, "rpy");
    if (!rpy_node) return rpy_node.error();
    auto rpy = vector3(*rpy_node, field + ".rpy");
    if (!rpy) return rpy.error();
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = (Eigen::AngleAxisd((*rpy)[2], Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd((*rpy)[1], Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd((*rpy)[0], Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
    out.translation() = *xyz;
    return out;
  }

  Result<Eigen::Isometry3d> pose_field(const YAML::Node& parent, const std::string& parent_field,
                                       const std::string& key) const {
    auto node = child(parent, parent_field, key);
    if (!node) return node.error();
    return pose(*node, parent_field + "." + key);
  }

  Result<Capsule> capsule(const YAML::Node& node, const std::string& field) const {
    if (auto status = known_keys(node, field, {"radius_m", "a_m", "b_m"}); !status) {
      return status.error();
    }
    Capsule out;
    auto radius_node = child(node, field, "radius_m");
    if (!radius_node) return radius_node.error();
    auto radius = number(*radius_node, field + ".radius_m");
    if (!radius) return radius.error();
    if (*radius < 0 || *radius > 1.0) {
      return error(*radius_node, field + ".radius_m",
                   cat("must be a radius in [0, 1] m, got ", *radius));
    }
    out.radius_m = *radius;
    for (const char* key : {"a_m", "b_m"}) {
      auto point_node = child(node, field, key);
      if (!point_node) return point_node.error();
      auto point = vector3(*point_node, field + "." + key);
      if (!point) return point.error();
      (std::string(key) == "a_m" ? out.a_m : out.b_m) = *point;
    }
    return out;
  }

  // A joint; `with_capsules` for arm joints (the head's links carry no collision geometry).
  Result<Joint> joint(const YAML::Node& node, const std::string& field, bool with_capsules) const {
    auto keys =
        with_capsules
            ? known_keys(
                  node, field,
                  {"name", "type", "origin", "axis", "limits_rad", "velocity_rad_s", "capsules"})
            : known_keys(node, field,
                         {"name", "type", "origin", "axis", "limits_rad", "velocity_rad_s"});
    if (!keys) return keys.error();
    Joint out;
    auto name = child(node, field, "name");
    if (!name) return name.error();
    if (!name->IsScalar() || name->Scalar().empty()) {
      return error(*name, field + ".name", cat("expected a joint name, got ", shown(*name)));
    }
    out.name = name->Scalar();

    auto type = child(node, field, "type");
    if (!type) return type.error();
    if (type->IsScalar() && type->Scalar() == "revolute") {
      out.type = JointType::revolute;
    } else if (type->IsScalar() && type->Scalar() == "continuous") {
      out.type = JointType::continuous;
    } else {
      return error(*type, field + ".type",
                   cat("expected revolute or continuous, got ", shown(*type)));
    }

    auto origin = pose_field(node, field, "origin");
    if (!origin) return origin.error();
    out.origin = *origin;

    auto axis_node = child(node, field, "axis");
    if (!axis_node) return axis_node.error();
    auto axis = vector3(*axis_node, field + ".axis");
    if (!axis) return axis.error();
    if (std::abs(axis->norm() - 1.0) > 1e-6) {
      return error(*axis_node, field + ".axis",
                   cat("must be a unit vector, got [", (*axis)[0], ", ", (*axis)[1], ", ",
                       (*axis)[2], "] of length ", axis->norm()));
    }
    out.axis = axis->normalized();

    const YAML::Node limits = node["limits_rad"];
    if (out.type == JointType::revolute) {
      if (!limits) return Error{cat(where(node), field, ".limits_rad: missing (revolute joint)")};
      auto values = numbers(limits, field + ".limits_rad", 2);
      if (!values) return values.error();
      if ((*values)[0] > (*values)[1]) {
        return error(limits, field + ".limits_rad",
                     cat("lower limit ", (*values)[0], " is above upper limit ", (*values)[1]));
      }
      if ((*values)[0] < -2 * kPi || (*values)[1] > 2 * kPi) {
        return error(limits, field + ".limits_rad",
                     cat("limits must lie in [-2pi, 2pi] rad (degrees?), got [", (*values)[0], ", ",
                         (*values)[1], "]"));
      }
      out.lower_rad = (*values)[0];
      out.upper_rad = (*values)[1];
    } else if (limits) {
      return error(limits, field + ".limits_rad", "a continuous joint has no position limits");
    }

    auto velocity_node = child(node, field, "velocity_rad_s");
    if (!velocity_node) return velocity_node.error();
    auto velocity = number(*velocity_node, field + ".velocity_rad_s");
    if (!velocity) return velocity.error();
    if (*velocity <= 0) {
      return error(*velocity_node, field + ".velocity_rad_s",
                   cat("must be positive, got ", *velocity));
    }
    out.velocity_rad_s = *velocity;

    if (with_capsules) {
      auto capsules = child(node, field, "capsules");
      if (!capsules) return capsules.error();
      if (!capsules->IsSequence()) {
        return error(*capsules, field + ".capsules",
                     cat("expected a list of capsules, got ", shown(*capsules)));
      }
      for (std::size_t i = 0; i < capsules->size(); ++i) {
        auto one = capsule((*capsules)[i], cat(field, ".capsules[", i, "]"));
        if (!one) return one.error();
        out.capsules.push_back(*one);
      }
    }
    return out;
  }

  Result<ArmModel> arm(const YAML::Node& node, const std::string& field, Side side) const {
    if (auto status = known_keys(node, field, {"mount_in_torso", "joints", "tool_in_last_link"});
        !status) {
      return status.error();
    }
    ArmModel out;
    out.side = side;
    auto mount = pose_field(node, field, "mount_in_torso");
    if (!mount) return mount.error();
    out.mount = *mount;
    auto joints = child(node, field, "joints");
    if (!joints) return joints.error();
    if (!joints->IsSequence() || joints->size() != kArmDof) {
      return error(*joints, field + ".joints",
                   cat("expected a list of ", kArmDof, " joints (shoulder pan to wrist roll), got ",
                       shown(*joints)));
    }
    std::set<std::string> names;
    for (int i = 0; i < kArmDof; ++i) {
      const std::string joint_field = cat(field, ".joints[", i, "]");
      auto one = joint((*joints)[i], joint_field, true);
      if (!one) return one.error();
      if (!names.insert(one->name).second) {
        return error((*joints)[i], joint_field + ".name", cat("'", one->name, "' given twice"));
      }
      out.joints[i] = std::move(*one);
    }
    auto tool = pose_field(node, field, "tool_in_last_link");
    if (!tool) return tool.error();
    out.tool = *tool;
    return out;
  }

  Result<RobotModel> model(const YAML::Node& root) const {
    if (auto status = known_keys(root, "", {"format", "base", "torso", "table", "arms", "head"});
        !status) {
      return status.error();
    }
    RobotModel out;
    out.source = source();

    auto format = child(root, "", "format");
    if (!format) return format.error();
    if (!format->IsScalar() || format->Scalar() != "unfurl-robot-1") {
      return error(*format, "format", cat("expected unfurl-robot-1, got ", shown(*format)));
    }

    auto base = child(root, "", "base");
    if (!base) return base.error();
    if (auto status = known_keys(
            *base, "base",
            {"pose_in_world", "travel_limits_m", "lateral_limits_m", "travel_speed_m_s"});
        !status) {
      return status.error();
    }
    auto base_pose = pose_field(*base, "base", "pose_in_world");
    if (!base_pose) return base_pose.error();
    out.base_in_world = *base_pose;
    // Optional: without travel limits the base stands still (a fixed-base robot).
    for (auto [key, limits] : {std::pair{"travel_limits_m", &out.base_travel_limits_m},
                               std::pair{"lateral_limits_m", &out.base_lateral_limits_m}}) {
      if (!(*base)[key]) continue;
      const YAML::Node node = (*base)[key];
      const std::string field = cat("base.", key);
      auto range = numbers(node, field, 2);
      if (!range) return range.error();
      if ((*range)[0] > 0 || (*range)[1] < 0) {
        return error(node, field,
                     cat("must contain 0 (where the base starts), got [", (*range)[0], ", ",
                         (*range)[1], "]"));
      }
      *limits = {(*range)[0], (*range)[1]};
    }
    if ((*base)["travel_speed_m_s"]) {
      const YAML::Node speed_node = (*base)["travel_speed_m_s"];
      auto speed = number(speed_node, "base.travel_speed_m_s");
      if (!speed) return speed.error();
      if (!(*speed > 0 && *speed <= 2.0)) {
        return error(speed_node, "base.travel_speed_m_s",
                     cat("must be in (0, 2] m/s, got ", *speed));
      }
      out.base_travel_speed_m_s = *speed;
    }

    auto torso = child(root, "", "torso");
    if (!torso) return torso.error();
    if (auto status = known_keys(*torso, "torso", {"origin_in_base", "lift_m", "lift_limits_m"});
        !status) {
      return status.error();
    }
    auto torso_origin = pose_field(*torso, "torso", "origin_in_base");
    if (!torso_origin) return torso_origin.error();
    out.torso_origin_in_base = *torso_origin;
    auto limits_node = child(*torso, "torso", "lift_limits_m");
    if (!limits_node) return limits_node.error();
    auto limits = numbers(*limits_node, "torso.lift_limits_m", 2);
    if (!limits) return limits.error();
    if ((*limits)[0] > (*limits)[1]) {
      return error(*limits_node, "torso.lift_limits_m",
                   cat("lower limit ", (*limits)[0], " is above upper limit ", (*limits)[1]));
    }
    out.torso_lift_limits_m = {(*limits)[0], (*limits)[1]};
    auto lift_node = child(*torso, "torso", "lift_m");
    if (!lift_node) return lift_node.error();
    auto lift = number(*lift_node, "torso.lift_m");
    if (!lift) return lift.error();
    if (*lift < (*limits)[0] || *lift > (*limits)[1]) {
      return error(
          *lift_node, "torso.lift_m",
          cat(*lift, " is outside lift_limits_m [", (*limits)[0], ", ", (*limits)[1], "]"));
    }
    out.torso_lift_m = *lift;

    auto table = child(root, "", "table");
    if (!table) return table.error();
    if (auto status = known_keys(*table, "table", {"center_m", "size_m"}); !status) {
      return status.error();
    }
    auto center_node = child(*table, "table", "center_m");
    if (!center_node) return center_node.error();
    auto center = vector3(*center_node, "table.center_m");
    if (!center) return center.error();
    auto size_node = child(*table, "table", "size_m");
    if (!size_node) return size_node.error();
    auto size = vector3(*size_node, "table.size_m");
    if (!size) return size.error();
    if (size->minCoeff() <= 0) {
      return error(*size_node, "table.size_m",
                   cat("every edge must be positive, got [", (*size)[0], ", ", (*size)[1], ", ",
                       (*size)[2], "]"));
    }
    out.table.pose = Eigen::Isometry3d::Identity();
    out.table.pose.translation() = *center;
    out.table.half_extents_m = *size / 2;

    auto arms = child(root, "", "arms");
    if (!arms) return arms.error();
    if (auto status = known_keys(*arms, "arms", {"left", "right"}); !status) {
      return status.error();
    }
    for (Side side : {Side::left, Side::right}) {
      auto node = child(*arms, "arms", to_string(side));
      if (!node) return node.error();
      auto one = arm(*node, cat("arms.", to_string(side)), side);
      if (!one) return one.error();
      out.arms[static_cast<int>(side)] = std::move(*one);
    }

    auto head = child(root, "", "head");
    if (!head) return head.error();
    if (auto status = known_keys(*head, "head", {"mount_in_torso", "pan", "tilt", "stereo"});
        !status) {
      return status.error();
    }
    auto head_mount = pose_field(*head, "head", "mount_in_torso");
    if (!head_mount) return head_mount.error();
    out.head.mount = *head_mount;
    for (const char* key : {"pan", "tilt"}) {
      auto node = child(*head, "head", key);
      if (!node) return node.error();
      auto one = joint(*node, cat("head.", key), false);
      if (!one) return one.error();
      if (one->type != JointType::revolute) {
        return error(*node, cat("head.", key, ".type"), "the head's joints are revolute");
      }
      (std::string(key) == "pan" ? out.head.pan : out.head.tilt) = std::move(*one);
    }
    auto stereo = child(*head, "head", "stereo");
    if (!stereo) return stereo.error();
    if (auto status =
            known_keys(*stereo, "head.stereo", {"left_optical_in_tilt", "right_optical_in_tilt"});
        !status) {
      return status.error();
    }
    auto left_eye = pose_field(*stereo, "head.stereo", "left_optical_in_tilt");
    if (!left_eye) return left_eye.error();
    auto right_eye = pose_field(*stereo, "head.stereo", "right_optical_in_tilt");
    if (!right_eye) return right_eye.error();
    out.head.optical_in_tilt = {*left_eye, *right_eye};
    return out;
  }
};

}  // namespace

Eigen::Isometry3d RobotModel::base_footprint_in_world() const {
  Eigen::Isometry3d travel = Eigen::Isometry3d::Identity();
  travel.translation() = Eigen::Vector3d(base_travel_m, base_lateral_m, 0);
  return base_in_world * travel;
}

RobotModel RobotModel::with_base_travel(double travel_m) const {
  return with_base_at(travel_m, base_lateral_m);
}

RobotModel RobotModel::with_base_at(double travel_m, double lateral_m) const {
  assert(travel_m >= base_travel_limits_m[0] - 1e-9 && travel_m <= base_travel_limits_m[1] + 1e-9);
  assert(lateral_m >= base_lateral_limits_m[0] - 1e-9 &&
         lateral_m <= base_lateral_limits_m[1] + 1e-9);
  RobotModel moved = *this;
  moved.base_travel_m = travel_m;
  moved.base_lateral_m = lateral_m;
  return moved;
}

Eigen::Isometry3d RobotModel::torso_in_world() const {
  Eigen::Isometry3d lift = Eigen::Isometry3d::Identity();
  lift.translation() = Eigen::Vector3d(0, 0, torso_lift_m);
  return base_footprint_in_world() * torso_origin_in_base * lift;
}

double RobotModel::table_top_z_m() const {
  // The table box is axis-aligned in the world (only its centre is configurable).
  return table.pose.translation().z() + table.half_extents_m.z();
}

std::array<Eigen::Isometry3d, kArmDof> RobotModel::link_poses(Side side, const ArmJoints& q) const {
  const ArmModel& model = arm(side);
  std::array<Eigen::Isometry3d, kArmDof> out;
  Eigen::Isometry3d frame = torso_in_world() * model.mount;
  for (int i = 0; i < kArmDof; ++i) {
    frame = frame * model.joints[i].transform(q[i]);
    out[i] = frame;
  }
  return out;
}

Eigen::Isometry3d RobotModel::tool_pose(Side side, const ArmJoints& q) const {
  return link_poses(side, q)[kArmDof - 1] * arm(side).tool;
}

Eigen::Matrix<double, 6, kArmDof> RobotModel::tool_jacobian(Side side, const ArmJoints& q) const {
  const ArmModel& model = arm(side);
  const auto links = link_poses(side, q);
  const Eigen::Vector3d tool = (links[kArmDof - 1] * model.tool).translation();
  Eigen::Matrix<double, 6, kArmDof> jacobian;
  for (int i = 0; i < kArmDof; ++i) {
    // The rotation about the axis leaves the axis and the joint origin where they are, so the
    // child link frame gives both.
    const Eigen::Vector3d axis = links[i].linear() * model.joints[i].axis;
    const Eigen::Vector3d origin = links[i].translation();
    jacobian.block<3, 1>(0, i) = axis.cross(tool - origin);
    jacobian.block<3, 1>(3, i) = axis;
  }
  return jacobian;
}

std::vector<RobotModel::WorldCapsule> RobotModel::arm_capsules(Side side,
                                                               const ArmJoints& q) const {
  const ArmModel& model = arm(side);
  const auto links = link_poses(side, q);
  std::vector<WorldCapsule> out;
  for (int i = 0; i < kArmDof; ++i) {
    for (const Capsule& local : model.joints[i].capsules) {
      out.push_back({i, {local.radius_m, links[i] * local.a_m, links[i] * local.b_m}});
    }
  }
  return out;
}

Eigen::Vector3d RobotModel::shoulder_position(Side side) const {
  return (torso_in_world() * arm(side).mount * arm(side).joints[0].origin).translation();
}

double RobotModel::reach_bound_m(Side side) const {
  const ArmModel& model = arm(side);
  double bound = model.tool.translation().norm();
  for (int i = 1; i < kArmDof; ++i) bound += model.joints[i].origin.translation().norm();
  return bound;
}

Eigen::Isometry3d RobotModel::head_camera_pose(double pan_rad, double tilt_rad,
                                               StereoEye eye) const {
  return torso_in_world() * head.mount * head.pan.transform(pan_rad) *
         head.tilt.transform(tilt_rad) * head.optical_in_tilt[static_cast<int>(eye)];
}

bool RobotModel::head_angles_within_limits(double pan_rad, double tilt_rad) const {
  return pan_rad >= head.pan.lower_rad && pan_rad <= head.pan.upper_rad &&
         tilt_rad >= head.tilt.lower_rad && tilt_rad <= head.tilt.upper_rad;
}

Result<RobotModel::HeadAngles> RobotModel::head_angles_to_look_at(const Eigen::Vector3d& point,
                                                                  StereoEye eye) const {
  // Gauss-Newton on the point's normalised image coordinates (x/z, y/z), which the optical axis
  // zeroes; pan moves mostly x, tilt mostly y. Central differences: two angles, cheap.
  const auto in_camera = [&](const HeadAngles& angles) -> Eigen::Vector3d {
    return head_camera_pose(angles.pan_rad, angles.tilt_rad, eye).inverse() * point;
  };
  const Eigen::Vector3d from_pan =
      (torso_in_world() * head.mount * head.pan.origin).inverse() * point;
  HeadAngles angles{std::atan2(from_pan.y(), from_pan.x()),
                    std::atan2(-from_pan.z(), std::hypot(from_pan.x(), from_pan.y()))};
  for (int iteration = 0; iteration < 30; ++iteration) {
    const Eigen::Vector3d local = in_camera(angles);
    if (local.z() <= 0) break;  // behind the camera: the start was hopeless
    const Eigen::Vector2d r(local.x() / local.z(), local.y() / local.z());
    if (r.norm() < 1e-9) break;
    Eigen::Matrix2d jacobian;
    constexpr double h = 1e-6;
    for (int k = 0; k < 2; ++k) {
      HeadAngles plus = angles, minus = angles;
      (k == 0 ? plus.pan_rad : plus.tilt_rad) += h;
      (k == 0 ? minus.pan_rad : minus.tilt_rad) -= h;
      const Eigen::Vector3d a = in_camera(plus), b = in_camera(minus);
      jacobian.col(k) = (Eigen::Vector2d(a.x() / a.z(), a.y() / a.z()) -
                         Eigen::Vector2d(b.x() / b.z(), b.y() / b.z())) /
                        (2 * h);
    }
    const Eigen::Vector2d step = jacobian.colPivHouseholderQr().solve(-r);
    if (!step.allFinite()) break;
    angles.pan_rad += step[0];
    angles.tilt_rad += step[1];
  }
  const Eigen::Vector3d local = in_camera(angles);
  const double off_axis_rad = std::atan2(local.head<2>().norm(), local.z());
  if (!(off_axis_rad < 1e-6)) {
    return Error{cat("the head cannot look at (", point.x(), ", ", point.y(), ", ", point.z(),
                     "): the closest view leaves it ", off_axis_rad, " rad off the optical axis")};
  }
  if (!head_angles_within_limits(angles.pan_rad, angles.tilt_rad)) {
    return Error{cat("the head cannot look at (", point.x(), ", ", point.y(), ", ", point.z(),
                     "): it needs pan ", angles.pan_rad, " rad, tilt ", angles.tilt_rad,
                     " rad (limits pan [", head.pan.lower_rad, ", ", head.pan.upper_rad,
                     "], tilt [", head.tilt.lower_rad, ", ", head.tilt.upper_rad, "])")};
  }
  return angles;
}

bool RobotModel::within_limits(Side side, const ArmJoints& q, double tolerance_rad) const {
  const ArmModel& model = arm(side);
  for (int i = 0; i < kArmDof; ++i) {
    const Joint& joint = model.joints[i];
    if (!std::isfinite(q[i])) return false;
    if (!joint.limited()) continue;
    if (q[i] < joint.lower_rad - tolerance_rad || q[i] > joint.upper_rad + tolerance_rad) {
      return false;
    }
  }
  return true;
}

double RobotModel::joint_limit_margin_rad(Side side, const ArmJoints& q) const {
  const ArmModel& model = arm(side);
  double margin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kArmDof; ++i) {
    const Joint& joint = model.joints[i];
    if (!joint.limited()) continue;
    margin = std::min({margin, q[i] - joint.lower_rad, joint.upper_rad - q[i]});
  }
  return margin;
}

ArmJoints RobotModel::project_to_limits(Side side, const ArmJoints& q) const {
  const ArmModel& model = arm(side);
  ArmJoints out = q;
  for (int i = 0; i < kArmDof; ++i) {
    const Joint& joint = model.joints[i];
    if (joint.limited()) {
      out[i] = std::clamp(q[i], joint.lower_rad, joint.upper_rad);
    } else {
      out[i] = std::remainder(q[i], 2 * kPi);  // in [-pi, pi]
    }
  }
  return out;
}

ArmJoints RobotModel::nearest_turn(Side side, const ArmJoints& q,
                                   const ArmJoints& reference) const {
  ArmJoints out = q;
  for (int i = 0; i < kArmDof; ++i) {
    if (!arm(side).joints[i].limited()) {
      out[i] = reference[i] + std::remainder(q[i] - reference[i], 2 * kPi);
    }
  }
  return out;
}

ArmJoints RobotModel::mid_range(Side side) const {
  const ArmModel& model = arm(side);
  ArmJoints out;
  for (int i = 0; i < kArmDof; ++i) {
    const Joint& joint = model.joints[i];
    out[i] = joint.limited() ? (joint.lower_rad + joint.upper_rad) / 2 : 0.0;
  }
  return out;
}

Result<RobotModel> parse_robot_model(const std::string& yaml_text, const std::string& source) {
  auto root = YamlReader::parse_mapping(yaml_text, source,
                                        "a mapping with format, base, torso, table, arms, head");
  if (!root) return root.error();
  try {
    return Reader(source).model(*root);
  } catch (const YAML::Exception& e) {
    // yaml-cpp throws on some malformed shapes (e.g. a mapping key that is itself a list).
    return Error{cat(source, e.mark.line >= 0 ? cat(":", e.mark.line + 1) : "", ": ", e.msg)};
  }
}

Result<RobotModel> load_robot_model(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  return parse_robot_model(*text, path);
}

}  // namespace unfurl::robot
