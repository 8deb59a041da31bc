#include "unfurl/hw/hardware.hpp"

#include "unfurl/core/strings.hpp"

namespace unfurl::hw {

const char* to_string(LifecycleState state) {
  switch (state) {
    case LifecycleState::unconfigured:
      return "unconfigured";
    case LifecycleState::inactive:
      return "inactive";
    case LifecycleState::active:
      return "active";
  }
  return "?";
}

Status Hardware::transition(const char* call, LifecycleState from, LifecycleState to,
                            Status (Hardware::*hook)()) {
  std::lock_guard lock(transition_mutex_);
  const LifecycleState now = state_.load();
  if (now != from)
    return Error{
        cat(name_, ": ", call, ": needs state ", to_string(from), ", is ", to_string(now))};
  if (Status ok = (this->*hook)(); !ok)
    return Error{cat(name_, ": ", call, ": ", ok.error().message)};
  state_ = to;
  return {};
}

Status Hardware::configure() {
  return transition("configure", LifecycleState::unconfigured, LifecycleState::inactive,
                    &Hardware::on_configure);
}

Status Hardware::activate() {
  return transition("activate", LifecycleState::inactive, LifecycleState::active,
                    &Hardware::on_activate);
}

Status Hardware::deactivate() {
  return transition("deactivate", LifecycleState::active, LifecycleState::inactive,
                    &Hardware::on_deactivate);
}

Status Hardware::require_active(const char* call) const {
  const LifecycleState now = state_.load();
  if (now == LifecycleState::active) return {};
  return Error{cat(name_, ": ", call, ": not active (state ", to_string(now), ")")};
}

}  // namespace unfurl::hw
