// The lifecycle every hardware object (arm, gripper, camera) goes through, explicitly:
//   unconfigured --configure--> inactive --activate--> active --deactivate--> inactive
// (the ros2_control / managed-node lifecycle, reduced to what unfurl uses). A call in the wrong
// state is an error value naming the object, the call and the state, and changes nothing.
// Hardware objects are not copyable: each stands for one physical device.
#pragma once

#include <atomic>
#include <mutex>
#include <string>

#include "unfurl/core/result.hpp"

namespace unfurl::hw {

enum class LifecycleState { unconfigured, inactive, active };
const char* to_string(LifecycleState state);

class Hardware {
 public:
  explicit Hardware(std::string name) : name_(std::move(name)) {}
  Hardware(const Hardware&) = delete;
  Hardware& operator=(const Hardware&) = delete;
  virtual ~Hardware() = default;

  Status configure();
  Status activate();
  Status deactivate();
  LifecycleState lifecycle_state() const { return state_.load(); }
  const std::string& name() const { return name_; }

  // ok while the device works; otherwise what is wrong ("left arm: left arm joint 3: no state
  // report for 140 ms (deadline 100 ms)"). Inactive devices are healthy if configured.
  virtual Status health() const = 0;

 protected:
  virtual Status on_configure() { return {}; }
  virtual Status on_activate() { return {}; }
  virtual Status on_deactivate() { return {}; }
  // An error "NAME: CALL: not active (state S)" unless active.
  Status require_active(const char* call) const;

 private:
  Status transition(const char* call, LifecycleState from, LifecycleState to,
                    Status (Hardware::*hook)());

  std::string name_;
  std::mutex transition_mutex_;
  std::atomic<LifecycleState> state_{LifecycleState::unconfigured};
};

}  // namespace unfurl::hw
