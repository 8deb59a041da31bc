// The head calibration of firmware-config/camera.yaml, for the vision tests.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "unfurl/vision/camera_model.hpp"

namespace unfurl::vision::testing {

inline std::string calibration_path() {
  const char* dir = std::getenv("UNFURL_SOURCE_DIR");
  return std::string(dir ? dir : ".") + "/firmware-config/camera.yaml";
}

// The calibration every test uses; a test that gets here with a broken file fails loudly.
inline const CameraCalibration& head_calibration() {
  static const CameraCalibration calibration = [] {
    auto loaded = load_camera_calibration(calibration_path());
    if (!loaded) {
      ADD_FAILURE() << loaded.error().message;
      return CameraCalibration{};
    }
    return *loaded;
  }();
  return calibration;
}

}  // namespace unfurl::vision::testing
