#include "unfurl/vision/measure.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "unfurl/core/strings.hpp"

namespace unfurl::vision {

Result<Eigen::Vector3d> table_point(const PinholeCamera& camera, const Eigen::Vector2d& pixel,
                                    const Plane& table) {
  const auto point = intersect(camera.ray(pixel), table);
  if (!point) {
    return Error{cat("table_point: the ray through pixel (", pixel.transpose(),
                     ") does not meet the table plane in front of the camera")};
  }
  return *point;
}

namespace {

// Reprojection residuals (4) and their Jacobian (4×3) at world point x.
bool residuals(const StereoRig& rig, const Eigen::Vector2d& left_px,
               const Eigen::Vector2d& right_px, const Eigen::Vector3d& x,
               Eigen::Matrix<double, 4, 1>& r, Eigen::Matrix<double, 4, 3>& jacobian) {
  int row = 0;
  for (const auto& [camera, observed] :
       {std::pair<const PinholeCamera*, Eigen::Vector2d>{&rig.left, left_px},
        std::pair<const PinholeCamera*, Eigen::Vector2d>{&rig.right, right_px}}) {
    const Eigen::Isometry3d camera_from_world = camera->world_from_camera.inverse(Eigen::Isometry);
    const Eigen::Vector3d c = camera_from_world * x;
    if (!(c.z() > PinholeCamera::kMinDepthM)) return false;
    const double inv_z = 1.0 / c.z();
    r(row) = camera->cx + camera->fx * c.x() * inv_z - observed.x();
    r(row + 1) = camera->cy + camera->fy * c.y() * inv_z - observed.y();
    Eigen::Matrix<double, 2, 3> d_pixel_d_camera;
    d_pixel_d_camera << camera->fx * inv_z, 0, -camera->fx * c.x() * inv_z * inv_z,  //
        0, camera->fy * inv_z, -camera->fy * c.y() * inv_z * inv_z;
    jacobian.middleRows<2>(row) = d_pixel_d_camera * camera_from_world.linear();
    row += 2;
  }
  return true;
}

}  // namespace

Result<StereoPoint> triangulate(const StereoRig& rig, const Eigen::Vector2d& left_px,
                                const Eigen::Vector2d& right_px) {
  const auto where = [&] {
    return cat("triangulate: left (", left_px.transpose(), "), right (", right_px.transpose(),
               "): ");
  };
  // Rays that nearly agree in direction meet (if at all) absurdly far away: below 1 mrad between
  // them the depth is beyond ~1000 baselines and not a measurement.
  const Ray left_ray = rig.left.ray(left_px), right_ray = rig.right.ray(right_px);
  if (left_ray.direction.cross(right_ray.direction).norm() < 1e-3) {
    return Error{cat(where(), "the viewing rays are parallel (no disparity)")};
  }
  // DLT: each view gives two rows u·P₃ − P₁, v·P₃ − P₂ of A X = 0; rows scaled by 1/f so the two
  // views weigh alike.
  Eigen::Matrix4d a;
  int row = 0;
  for (const auto& [camera, px] :
       {std::pair<const PinholeCamera*, Eigen::Vector2d>{&rig.left, left_px},
        std::pair<const PinholeCamera*, Eigen::Vector2d>{&rig.right, right_px}}) {
    const Eigen::Matrix<double, 3, 4> p = camera->projection_matrix();
    a.row(row++) = (px.x() * p.row(2) - p.row(0)) / camera->fx;
    a.row(row++) = (px.y() * p.row(2) - p.row(1)) / camera->fy;
  }
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d homogeneous = svd.matrixV().col(3);
  if (std::abs(homogeneous.w()) < 1e-12) {
    return Error{cat(where(), "the point is at infinity (no disparity)")};
  }
  Eigen::Vector3d x = homogeneous.head<3>() / homogeneous.w();

  Eigen::Matrix<double, 4, 1> r;
  Eigen::Matrix<double, 4, 3> jacobian;
  if (!residuals(rig, left_px, right_px, x, r, jacobian)) {
    return Error{cat(where(), "the point lands behind a camera (wrong match?)")};
  }
  // The DLT minimises an algebraic error; a few Gauss–Newton steps reach the reprojection-error
  // optimum (the problem is small and well conditioned for any real disparity).
  for (int iteration = 0; iteration < 10; ++iteration) {
    const Eigen::Vector3d step =
        (jacobian.transpose() * jacobian).ldlt().solve(-jacobian.transpose() * r);
    const Eigen::Vector3d candidate = x + step;
    Eigen::Matrix<double, 4, 1> r_new;
    Eigen::Matrix<double, 4, 3> j_new;
    if (!residuals(rig, left_px, right_px, candidate, r_new, j_new) ||
        r_new.squaredNorm() > r.squaredNorm()) {
      break;
    }
    x = candidate;
    r = r_new;
    jacobian = j_new;
    if (step.norm() < 1e-12) break;
  }
  return StereoPoint{x, std::sqrt(r.squaredNorm() / 2)};
}

Result<HeightMeasurement> measure_hanging_height(const PinholeCamera& camera, const cv::Mat1b& mask,
                                                 const Eigen::Vector3d& gripper_m) {
  if (mask.empty() || cv::countNonZero(mask) == 0) {
    return Error{"measure_hanging_height: no garment in the mask"};
  }
  // A garment cut off by the bottom of the frame has its lowest point out of view: its height
  // would come out short, so it is refused rather than reported low.
  if (cv::countNonZero(mask.row(mask.rows - 1)) > 0) {
    return Error{
        "measure_hanging_height: the garment reaches the bottom of the image, so its "
        "lowest point is out of view"};
  }
  Eigen::Vector3d towards_camera = camera.centre_m() - gripper_m;
  towards_camera.z() = 0;
  if (towards_camera.norm() < 1e-6) {
    return Error{"measure_hanging_height: the camera is straight above or below the gripper"};
  }
  const Plane hanging_plane{gripper_m, towards_camera.normalized()};

  HeightMeasurement best;
  double lowest_z = std::numeric_limits<double>::infinity();
  for (int col = 0; col < mask.cols; ++col) {
    int lowest_row = -1;
    for (int row = mask.rows - 1; row >= 0; --row) {
      if (mask(row, col)) {
        lowest_row = row;
        break;
      }
    }
    if (lowest_row < 0) continue;
    // Pixel centres are at integers, so the garment reaches down to the pixel's bottom edge.
    const Eigen::Vector2d pixel(col, lowest_row + 0.5);
    const auto point = intersect(camera.ray(pixel), hanging_plane);
    if (point && point->z() < lowest_z) {
      lowest_z = point->z();
      best.lowest_point_m = *point;
      best.lowest_px = pixel;
    }
  }
  if (!std::isfinite(lowest_z)) {
    return Error{"measure_hanging_height: no garment pixel looks onto the gripper's plane"};
  }
  best.height_m = gripper_m.z() - lowest_z;
  if (best.height_m <= 0) {
    return Error{cat("measure_hanging_height: the lowest garment point (z = ", lowest_z,
                     " m) is not below the gripper (z = ", gripper_m.z(), " m)")};
  }
  return best;
}

}  // namespace unfurl::vision
