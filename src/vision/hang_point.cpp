#include "unfurl/vision/hang_point.hpp"

#include <cmath>
#include <limits>

#include "unfurl/vision/contour.hpp"
#include "unfurl/vision/measure.hpp"

namespace unfurl::vision {

Result<HangPointReading> locate_hang_point(const StereoRig& rig, const cv::Mat1b& right_unshaved,
                                           const Eigen::Vector2d& left_px, double across_run,
                                           const std::optional<Eigen::Vector2d>& right_px_hint,
                                           const Eigen::Vector3d& gripper_m) {
  const PinholeCamera& left_camera = rig.left;
  Eigen::Vector3d facing = left_camera.centre_m() - gripper_m;
  facing.z() = 0;
  if (facing.norm() < 1e-6) return Error{"the camera is above the gripper"};
  const auto guess = intersect(left_camera.ray(left_px), Plane{gripper_m, facing.normalized()});
  if (!guess) return Error{"the pixel's ray misses the garment's plane"};
  HangPointReading reading;
  reading.left_px = left_px;
  reading.point_m = *guess;

  const double depth_m = (left_camera.world_from_camera.inverse() * *guess).z();
  const double expected_u =
      left_px.x() - (depth_m > 0.05 ? left_camera.fx * (rig.baseline_m() / depth_m) : 0.0);
  double best_distance = std::numeric_limits<double>::infinity();
  if (right_px_hint) {
    reading.right_px = *right_px_hint;
    best_distance = 0;
  }
  for (int dv = 0; dv <= 3 && !std::isfinite(best_distance); ++dv) {
    for (int v : {static_cast<int>(left_px.y()) - dv, static_cast<int>(left_px.y()) + dv}) {
      for (const RowRun& run : row_runs(right_unshaved, v)) {
        const double u = run.first + across_run * (run.last - run.first);
        if (std::abs(u - expected_u) < best_distance) {
          best_distance = std::abs(u - expected_u);
          reading.right_px = Eigen::Vector2d(u, v);
        }
      }
    }
  }
  if (reading.right_px.x() < 0) return reading;
  // A wrong run on the row still triangulates exactly: the point must also hang below the
  // gripper, near it horizontally, and at about the guess's depth.
  auto point = triangulate(rig, left_px, reading.right_px);
  if (point && point->reprojection_error_px < 3.0 && point->point_m.z() < gripper_m.z() - 0.1 &&
      (point->point_m - gripper_m).head<2>().norm() < 0.6 &&
      (right_px_hint || std::abs((left_camera.world_from_camera.inverse() * point->point_m).z() -
                                 depth_m) < 0.3 * depth_m)) {
    reading.point_m = point->point_m;
    reading.triangulated = true;
  }
  return reading;
}

Result<HangPointReading> locate_lowest_point(const StereoRig& rig, const EyeMasks& left,
                                             const EyeMasks& right,
                                             const Eigen::Vector3d& gripper_m) {
  const auto left_px = lowest_tip_point(left.opened, left.unshaved);
  if (!left_px) return Error{"no garment in the left image"};
  if (left_px->y() >= left.unshaved.rows - 2) {
    return Error{"the garment reaches the bottom of the left image (out of view)"};
  }
  const auto right_lowest = lowest_tip_point(right.opened, right.unshaved);
  const bool same_tip = right_lowest && std::abs(right_lowest->y() - left_px->y()) <= 2.0 &&
                        right_lowest->x() < left_px->x();
  return locate_hang_point(rig, right.unshaved, *left_px, 0.5,
                           same_tip ? right_lowest : std::nullopt, gripper_m);
}

}  // namespace unfurl::vision
