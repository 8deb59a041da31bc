// A parallel-jaw gripper (PR2-class): open, or close with a force limit; it reports its opening
// and whether it closed on something.
#pragma once

#include <cstdint>

#include "unfurl/core/result.hpp"
#include "unfurl/hw/hardware.hpp"

namespace unfurl::hw {

struct GripperReading {
  double opening_m = 0;
  double force_n = 0;
  bool holding = false;  // closed on something (stopped before fully closed)
  bool closing = false;  // the last command was close
  int64_t report_ns = 0;
};

class Gripper : public Hardware {
 public:
  using Hardware::Hardware;

  virtual Status open() = 0;
  virtual Status close(double force_n) = 0;
  virtual Result<GripperReading> state() const = 0;
};

}  // namespace unfurl::hw
