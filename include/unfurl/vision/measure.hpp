// Metric measurements from pixels: the height of a garment held by one gripper (§IV-B), points
// on the table (ray ∩ table plane) and points in the air (stereo triangulation).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "unfurl/core/result.hpp"
#include "unfurl/vision/camera_model.hpp"

namespace unfurl::vision {

// The table point seen at `pixel`: the viewing ray meets the plane. Errors when the ray is
// parallel to the plane or meets it behind the camera (the pixel looks above the horizon).
Result<Eigen::Vector3d> table_point(const PinholeCamera& camera, const Eigen::Vector2d& pixel,
                                    const Plane& table);

struct StereoPoint {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  double reprojection_error_px = 0;  // RMS over both images
};

// The 3D point seen at `left_px` in the left image and `right_px` in the right one: linear
// triangulation (DLT, homogeneous least squares), then Gauss–Newton on the reprojection error in
// both images. Errors when the rays are (nearly) parallel, i.e. no positive disparity, or the
// point lands behind a camera.
Result<StereoPoint> triangulate(const StereoRig& rig, const Eigen::Vector2d& left_px,
                                const Eigen::Vector2d& right_px);

struct HeightMeasurement {
  double height_m = 0;  // vertical distance from the gripper down to the lowest garment point
  Eigen::Vector3d lowest_point_m = Eigen::Vector3d::Zero();  // on the gripper's vertical plane
  Eigen::Vector2d lowest_px = Eigen::Vector2d::Zero();       // its image point
};

// The height of a garment held by one gripper at `gripper_m` (§IV-B). A garment hanging from
// one point lies near the vertical plane through the gripper that faces the camera (normal =
// the horizontal direction from the gripper to the camera). The bottom edge of the lowest garment
// pixel of every mask column is back-projected onto that plane, and the lowest of those
// points is the garment's lowest point; working per column rather than with the single lowest
// pixel keeps the answer right when the plane is not parallel to the image rows. A garment
// turned by ψ out of that plane reads up to w·sin ψ·tan(elevation) too long (w: how far its
// lowest points lie sideways from the gripper). Errors for an empty mask, a garment that reaches
// the bottom of the image (its lowest point is out of view), a camera straight above the
// gripper, or a lowest point not below the gripper.
Result<HeightMeasurement> measure_hanging_height(const PinholeCamera& camera, const cv::Mat1b& mask,
                                                 const Eigen::Vector3d& gripper_m);

}  // namespace unfurl::vision
