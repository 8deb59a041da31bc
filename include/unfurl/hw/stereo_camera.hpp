// The head's stereo camera pair.
#pragma once

#include "unfurl/core/result.hpp"
#include "unfurl/hw/hardware.hpp"
#include "unfurl/hw/stereo_frame.hpp"

namespace unfurl::hw {

class StereoCamera : public Hardware {
 public:
  using Hardware::Hardware;
  // The newest complete pair; an error before the first one or when the camera failed.
  virtual Result<StereoFrame> latest_frame() const = 0;
};

}  // namespace unfurl::hw
