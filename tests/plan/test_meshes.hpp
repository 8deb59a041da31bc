// Small meshes for the planner tests: a regular single-sheet grid (its folds put vertices exactly
// on top of each other) and the hand towel of garments/test, with its geodesics.
#pragma once

#include <Eigen/Core>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "../support/test_support.hpp"
#include "unfurl/core/result.hpp"
#include "unfurl/garment/mesh.hpp"
#include "unfurl/robot/robot_model.hpp"

namespace unfurl::plan::testing {

using testing_support::require;
using testing_support::source_dir;

// firmware-config/pr2.yaml, loaded once per test binary.
inline const robot::RobotModel& pr2() {
  static const robot::RobotModel model =
      require(robot::load_robot_model(source_dir() + "/firmware-config/pr2.yaml"));
  return model;
}

// (cells + 1)² vertices spaced `pitch_m` apart in the z = 0 plane, centred on the origin; vertex
// (a, b) is a·(cells + 1) + b at u = (a − cells/2)·pitch, v = (b − cells/2)·pitch.
inline garment::Mesh grid_sheet(int cells, double pitch_m) {
  garment::Mesh mesh;
  const int side = cells + 1;
  mesh.rest_m.resize(3, side * side);
  for (int a = 0; a < side; ++a) {
    for (int b = 0; b < side; ++b) {
      mesh.rest_m.col(a * side + b) =
          Eigen::Vector3d((a - cells / 2.0) * pitch_m, (b - cells / 2.0) * pitch_m, 0);
    }
  }
  for (int a = 0; a < cells; ++a) {
    for (int b = 0; b < cells; ++b) {
      const int v00 = a * side + b, v10 = v00 + side, v01 = v00 + 1, v11 = v10 + 1;
      mesh.triangles.push_back({v00, v10, v11});
      mesh.triangles.push_back({v00, v11, v01});
    }
  }
  return mesh;
}

}  // namespace unfurl::plan::testing
