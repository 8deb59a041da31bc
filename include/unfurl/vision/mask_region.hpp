// Image regions to leave out of the garment mask: the grippers and arms, whose image positions
// are known from the robot's pose (the caller projects them; project_ball / project_capsule
// help with the usual shapes).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <variant>
#include <vector>

#include "unfurl/vision/camera_model.hpp"

namespace unfurl::vision {

struct CircleRegion {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double radius_px = 0;
};

// All points within radius_px of the segment a–b (an arm link seen from the side).
struct CapsuleRegion {
  Eigen::Vector2d a_px = Eigen::Vector2d::Zero(), b_px = Eigen::Vector2d::Zero();
  double radius_px = 0;
};

// A simple polygon (convex or not), corners in order.
struct PolygonRegion {
  std::vector<Eigen::Vector2d> corners_px;
};

using MaskRegion = std::variant<CircleRegion, CapsuleRegion, PolygonRegion>;

// Sets the pixels of every region to `value` (regions may reach outside the image). `mask`
// holds the image from pixel `origin_px` on (a crop of the frame; zero for the whole frame).
void paint_regions(cv::Mat1b& mask, std::span<const MaskRegion> regions, uchar value,
                   const Eigen::Vector2d& origin_px = Eigen::Vector2d::Zero());

// The image of a ball (a gripper) as a circle that covers it: nothing when its centre is not in
// front of the camera. The radius reaches the far end of the ball's elliptic image (a covering
// circle, a little larger than the ball off the optical axis), plus `margin_px`. Nothing either
// when the ball lies wholly outside the cone through the image's corners (it cannot be seen); a
// ball that reaches 90° off the axis while still in that cone covers the whole image.
std::optional<CircleRegion> project_ball(const PinholeCamera& camera,
                                         const Eigen::Vector3d& centre_m, double radius_m,
                                         double margin_px = 2);

// The image of a capsule (an arm link between two points) as a 2D capsule around the projected
// axis, with the radius of the nearer end. Nothing when an end is not in front of the camera.
std::optional<CapsuleRegion> project_capsule(const PinholeCamera& camera,
                                             const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                                             double radius_m, double margin_px = 2);

}  // namespace unfurl::vision
