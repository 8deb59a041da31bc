// A chain of position-controlled joints: one PR2 arm (7 joints) or the head (pan, tilt).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/hw/hardware.hpp"

namespace unfurl::hw {

struct JointLimits {
  double lower_rad = -3.14159;
  double upper_rad = 3.14159;
  double max_velocity_rad_s = 1.0;
  double max_effort_nm = 30.0;
};

struct JointReading {
  double position_rad = 0;
  double velocity_rad_s = 0;
  double effort_nm = 0;
  uint8_t status = 0;  // kJoint* bits of can_protocol.hpp
};

struct ArmState {
  std::vector<JointReading> joints;
  int64_t oldest_report_ns = 0;  // receive time of the oldest joint's latest report
};

class Arm : public Hardware {
 public:
  using Hardware::Hardware;

  virtual size_t joint_count() const = 0;
  virtual std::span<const JointLimits> limits() const = 0;
  // Move every joint toward position_rad[j] at no more than velocity_limit_rad_s[j]. Targets
  // outside the limits are refused as a whole (nothing is sent), naming the joint and value.
  virtual Status set_joint_targets(std::span<const double> position_rad,
                                   std::span<const double> velocity_limit_rad_s) = 0;
  // The latest reports; an error if any joint has none within its deadline.
  virtual Result<ArmState> joint_states() const = 0;
};

}  // namespace unfurl::hw
