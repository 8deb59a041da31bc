// The head cameras as ideal pinhole cameras, and their calibration file.
//
// Frames (see firmware-config/camera.yaml, which repeats this):
// - world = the robot base: x forward, y left, z up, metres.
// - camera = OpenCV: origin at the optical centre, z forward along the optical axis, x right and
//   y down in the image.
// - pixels: (u, v) = (column, row); integer coordinates are pixel centres, so the top-left
//   pixel covers [-0.5, 0.5]² (OpenCV's convention, which cv::findContours and
//   cv::fillConvexPoly follow).
// Images are assumed rectified (no lens distortion): the PR2 driver publishes rectified frames
// and the world renders ideal ones.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>

#include "unfurl/core/result.hpp"

namespace unfurl::vision {

struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();      // world, metres
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // world, unit length
};

// A plane through `point_m` with unit `normal` (world frame).
struct Plane {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

// The point where `ray` meets `plane` in front of its origin (distance > 0), or nothing when
// the ray is parallel to the plane or points away from it.
std::optional<Eigen::Vector3d> intersect(const Ray& ray, const Plane& plane);

struct PinholeCamera {
  double fx = 340, fy = 340;      // focal lengths, pixels
  double cx = 319.5, cy = 239.5;  // principal point, pixels
  int width = 640, height = 480;  // image size, pixels
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();

  // Nearest depth (camera z, metres) that still projects; points closer or behind do not.
  static constexpr double kMinDepthM = 1e-6;

  // The pixel a world point lands on, or nothing when it is not in front of the camera. The
  // pixel may lie outside the image (silhouettes are rasterised partly off-screen).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world_m) const;
  // The same for a point already in the camera frame.
  std::optional<Eigen::Vector2d> project_camera(const Eigen::Vector3d& camera_m) const;
  // The viewing ray through a pixel: from the optical centre, unit direction, world frame.
  Ray ray(const Eigen::Vector2d& pixel) const;
  // Whether a pixel lies on the image (inside [-0.5, width - 0.5) × [-0.5, height - 0.5)).
  bool in_image(const Eigen::Vector2d& pixel) const;
  Eigen::Vector3d centre_m() const { return world_from_camera.translation(); }
  // 3×4 projection matrix K [R | t] mapping homogeneous world points to homogeneous pixels.
  Eigen::Matrix<double, 3, 4> projection_matrix() const;
};

// The head's stereo pair: rectified, `right` offset along the left camera's +x (the robot's
// right, world −y) by the baseline.
struct StereoRig {
  PinholeCamera left, right;
  double baseline_m() const { return (right.centre_m() - left.centre_m()).norm(); }
};

// Everything firmware-config/camera.yaml holds.
struct CameraCalibration {
  StereoRig stereo;
  Plane table;  // the table top, normal pointing up
};

// Loads and checks a calibration file. Errors name the file, the field and the value (e.g.
// "camera.yaml:7: left.fx_px: must be a positive focal length in pixels, got -340").
Result<CameraCalibration> load_camera_calibration(const std::string& path);
Result<StereoRig> load_stereo_calibration(const std::string& path);
Result<Plane> load_table_plane(const std::string& path);

}  // namespace unfurl::vision
