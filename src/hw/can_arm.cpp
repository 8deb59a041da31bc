#include "unfurl/hw/can_arm.hpp"

#include <cmath>

#include "unfurl/core/strings.hpp"

namespace unfurl::hw {

CanArm::CanArm(CanBus& bus, std::string name, std::vector<uint8_t> nodes,
               std::vector<JointLimits> limits)
    : Arm(std::move(name)), bus_(bus), nodes_(std::move(nodes)), limits_(std::move(limits)) {}

std::vector<uint8_t> CanArm::arm_nodes(Side side) {
  std::vector<uint8_t> nodes;
  for (int j = 0; j < kArmJointCount; ++j) nodes.push_back(arm_joint_node(side, j));
  return nodes;
}

std::vector<uint8_t> CanArm::head_nodes() {
  return {kHeadPanNode, kHeadTiltNode};
}

std::vector<uint8_t> CanArm::base_nodes() {
  return {kBaseTravelNode, kBaseLateralNode};
}

Status CanArm::on_configure() {
  if (nodes_.empty()) return Error{"no joints"};
  if (limits_.size() != nodes_.size())
    return Error{cat(limits_.size(), " joint limits for ", nodes_.size(), " joints")};
  for (size_t j = 0; j < nodes_.size(); ++j) {
    if (!is_joint_node(nodes_[j]))
      return Error{cat("joint ", j, ": node ", int(nodes_[j]), " is not a joint drive")};
    const JointLimits& l = limits_[j];
    if (!(l.lower_rad < l.upper_rad) || !(l.max_velocity_rad_s > 0))
      return Error{cat("joint ", j, ": limits [", l.lower_rad, ", ", l.upper_rad, "] rad, ",
                       l.max_velocity_rad_s, " rad/s are not a range")};
  }
  return {};
}

Status CanArm::on_activate() {
  for (uint8_t node : nodes_) bus_.watch(node);
  return {};
}

Status CanArm::on_deactivate() {
  for (uint8_t node : nodes_) bus_.unwatch(node);
  return {};
}

Status CanArm::set_joint_targets(std::span<const double> position_rad,
                                 std::span<const double> velocity_limit_rad_s) {
  if (Status ok = require_active("set_joint_targets"); !ok) return ok;
  if (position_rad.size() != nodes_.size() || velocity_limit_rad_s.size() != nodes_.size())
    return Error{cat(name(), ": set_joint_targets: ", position_rad.size(), " positions and ",
                     velocity_limit_rad_s.size(), " velocity limits for ", nodes_.size(),
                     " joints")};
  for (size_t j = 0; j < nodes_.size(); ++j) {
    const JointLimits& l = limits_[j];
    const double p = position_rad[j], v = velocity_limit_rad_s[j];
    if (!(p >= l.lower_rad && p <= l.upper_rad))
      return Error{cat(name(), ": joint ", j, " (", node_name(nodes_[j]), "): target ", p,
                       " rad outside [", l.lower_rad, ", ", l.upper_rad, "]")};
    if (!(v >= 0 && v <= l.max_velocity_rad_s))
      return Error{cat(name(), ": joint ", j, " (", node_name(nodes_[j]), "): velocity limit ", v,
                       " rad/s outside [0, ", l.max_velocity_rad_s, "]")};
  }
  if (Status ok = health(); !ok) return ok;
  ++sequence_;
  for (size_t j = 0; j < nodes_.size(); ++j)
    if (Status ok =
            bus_.send(JointTarget{nodes_[j], position_rad[j], velocity_limit_rad_s[j], sequence_});
        !ok)
      return Error{cat(name(), ": ", ok.error().message)};
  return {};
}

Result<ArmState> CanArm::joint_states() const {
  if (Status ok = require_active("joint_states"); !ok) return ok.error();
  ArmState state;
  state.oldest_report_ns = INT64_MAX;
  for (uint8_t node : nodes_) {
    // Faulted drives still report (their status bits say so); only a missing or overdue report
    // makes the state unknown.
    if (Status ok = bus_.report_status(node); !ok)
      return Error{cat(name(), ": ", ok.error().message)};
    auto report = bus_.joint_report(node);
    if (!report) return Error{cat(name(), ": ", node_name(node), ": no state report yet")};
    state.joints.push_back(JointReading{report->state.position_rad, report->state.velocity_rad_s,
                                        report->state.effort_nm, report->state.status});
    state.oldest_report_ns = std::min(state.oldest_report_ns, report->received_ns);
  }
  return state;
}

Status CanArm::health() const {
  if (lifecycle_state() == LifecycleState::unconfigured)
    return Error{cat(name(), ": not configured")};
  if (lifecycle_state() != LifecycleState::active) return {};
  for (uint8_t node : nodes_)
    if (Status ok = bus_.node_health(node); !ok)
      return Error{cat(name(), ": ", ok.error().message)};
  return {};
}

}  // namespace unfurl::hw
