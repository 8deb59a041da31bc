// The shipped PR2 model, loaded once for every robot test.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "unfurl/robot/robot_model.hpp"

namespace unfurl::robot::testing {

inline std::string source_dir() {
  const char* dir = std::getenv("UNFURL_SOURCE_DIR");
  return dir ? dir : ".";
}

inline std::string pr2_yaml_path() {
  return source_dir() + "/firmware-config/pr2.yaml";
}

inline const RobotModel& pr2() {
  static const RobotModel model = [] {
    auto loaded = load_robot_model(pr2_yaml_path());
    if (!loaded) {
      ADD_FAILURE() << loaded.error().message;
      std::abort();
    }
    return std::move(loaded).value();
  }();
  return model;
}

}  // namespace unfurl::robot::testing
