// One stereo frame pair from the head cameras as raw BGR8 bytes (hw does not depend on OpenCV;
// vision wraps the bytes in cv::Mat without copying).
#pragma once

#include <cstdint>
#include <vector>

namespace unfurl::hw {

struct RawImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> bgr;  // row-major, 3 bytes per pixel, width * height * 3 bytes
  bool operator==(const RawImage&) const = default;
};

struct StereoFrame {
  int64_t timestamp_ns = 0;  // capture time, CLOCK_MONOTONIC of the sender
  uint64_t sequence = 0;
  RawImage left;
  RawImage right;
  bool operator==(const StereoFrame&) const = default;
};

}  // namespace unfurl::hw
