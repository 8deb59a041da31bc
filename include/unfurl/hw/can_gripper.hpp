// A Gripper that is a drive on a CanBus.
#pragma once

#include <string>

#include "unfurl/hw/can_bus.hpp"
#include "unfurl/hw/gripper.hpp"

namespace unfurl::hw {

class CanGripper final : public Gripper {
 public:
  CanGripper(CanBus& bus, std::string name, uint8_t node, double max_force_n = 100.0);

  Status open() override;
  Status close(double force_n) override;
  Result<GripperReading> state() const override;
  Status health() const override;

 private:
  Status on_configure() override;
  Status on_activate() override;
  Status on_deactivate() override;

  CanBus& bus_;
  uint8_t node_;
  double max_force_n_;
  uint8_t sequence_ = 0;
};

}  // namespace unfurl::hw
