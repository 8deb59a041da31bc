#include "unfurl/hw/can_gripper.hpp"

#include "unfurl/core/strings.hpp"

namespace unfurl::hw {

CanGripper::CanGripper(CanBus& bus, std::string name, uint8_t node, double max_force_n)
    : Gripper(std::move(name)), bus_(bus), node_(node), max_force_n_(max_force_n) {}

Status CanGripper::on_configure() {
  if (!is_gripper_node(node_)) return Error{cat("node ", int(node_), " is not a gripper drive")};
  if (!(max_force_n_ > 0 && max_force_n_ <= kMaxGripperForceN))
    return Error{cat("max_force_n ", max_force_n_, " outside (0, ", kMaxGripperForceN, "]")};
  return {};
}

Status CanGripper::on_activate() {
  bus_.watch(node_);
  return {};
}

Status CanGripper::on_deactivate() {
  bus_.unwatch(node_);
  return {};
}

Status CanGripper::open() {
  if (Status ok = require_active("open"); !ok) return ok;
  if (Status ok = health(); !ok) return ok;
  return bus_.send(GripperCommand{node_, GripperAction::open, 0, ++sequence_});
}

Status CanGripper::close(double force_n) {
  if (Status ok = require_active("close"); !ok) return ok;
  if (!(force_n > 0 && force_n <= max_force_n_))
    return Error{cat(name(), ": close: force ", force_n, " N outside (0, ", max_force_n_, "]")};
  if (Status ok = health(); !ok) return ok;
  return bus_.send(GripperCommand{node_, GripperAction::close, force_n, ++sequence_});
}

Result<GripperReading> CanGripper::state() const {
  if (Status ok = require_active("state"); !ok) return ok.error();
  if (Status ok = bus_.report_status(node_); !ok)
    return Error{cat(name(), ": ", ok.error().message)};
  auto report = bus_.gripper_report(node_);
  if (!report) return Error{cat(name(), ": ", node_name(node_), ": no state report yet")};
  return GripperReading{report->state.opening_m, report->state.force_n, report->state.holding(),
                        (report->state.status & kGripperClosing) != 0, report->received_ns};
}

Status CanGripper::health() const {
  if (lifecycle_state() == LifecycleState::unconfigured)
    return Error{cat(name(), ": not configured")};
  if (lifecycle_state() != LifecycleState::active) return {};
  if (Status ok = bus_.node_health(node_); !ok) return Error{cat(name(), ": ", ok.error().message)};
  return {};
}

}  // namespace unfurl::hw
