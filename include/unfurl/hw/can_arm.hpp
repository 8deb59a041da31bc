// An Arm whose joints are drives on a CanBus (one node per joint).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "unfurl/hw/arm.hpp"
#include "unfurl/hw/can_bus.hpp"

namespace unfurl::hw {

class CanArm final : public Arm {
 public:
  // nodes[j] drives joint j; limits.size() must equal nodes.size() (checked by configure()).
  CanArm(CanBus& bus, std::string name, std::vector<uint8_t> nodes,
         std::vector<JointLimits> limits);
  // The PR2's left or right arm (nodes of can_protocol.hpp), the head (pan, tilt) and the base's
  // travel (one joint, metres).
  static std::vector<uint8_t> arm_nodes(Side side);
  static std::vector<uint8_t> head_nodes();
  static std::vector<uint8_t> base_nodes();

  size_t joint_count() const override { return nodes_.size(); }
  std::span<const JointLimits> limits() const override { return limits_; }
  Status set_joint_targets(std::span<const double> position_rad,
                           std::span<const double> velocity_limit_rad_s) override;
  Result<ArmState> joint_states() const override;
  Status health() const override;

 private:
  Status on_configure() override;
  Status on_activate() override;
  Status on_deactivate() override;

  CanBus& bus_;
  std::vector<uint8_t> nodes_;
  std::vector<JointLimits> limits_;
  uint8_t sequence_ = 0;
};

}  // namespace unfurl::hw
