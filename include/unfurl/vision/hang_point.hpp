// Points on a garment hanging from one gripper, seen by the head's stereo pair: the lowest point
// (§IV-A's regrasp target and §IV-B's height) and a point chosen by its pixel in the left image
// (unfurld's below-holder grasp). The left pixel's ray meets the vertical plane through the
// gripper facing the camera (where a hanging garment mostly lies) for a first guess; the same
// point is looked for in the right image and triangulated, and the triangulated point is kept
// only where it is consistent with the guess and the gripper.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>

#include "unfurl/core/result.hpp"
#include "unfurl/vision/camera_model.hpp"

namespace unfurl::vision {

// One eye's garment segmentation, with and without its opening: the opened mask finds the
// garment, the unshaved one keeps a sharp tip's last centimetre (lowest_tip_point).
struct EyeMasks {
  cv::Mat1b opened, unshaved;
};

struct HangPointReading {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();
  Eigen::Vector2d left_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d right_px = Eigen::Vector2d::Constant(-1);  // (−1, −1): not found
  // True: point_m triangulated from both pixels; false: the left ray ∩ the gripper's plane.
  bool triangulated = false;
};

// The garment point at `left_px` in the left image. `across_run` is where across its mask run
// the pixel lies (0 the run's left end, 1 its right end): the right image's match is taken on
// the same row (a rectified pair), in the run nearest to where the guess's disparity puts it, as
// far across it. `right_px_hint`, when given, is the right image's own pixel of the same point
// (both lowest tips on one row) and is used as the match. A match is kept when it reprojects
// within 3 px, lies more than 0.1 m below the gripper, within 0.6 m of it horizontally, and
// (without a hint) within 30% of the guess's depth. Errors when the camera is straight above the
// gripper or the left ray misses the plane.
Result<HangPointReading> locate_hang_point(const StereoRig& rig, const cv::Mat1b& right_unshaved,
                                           const Eigen::Vector2d& left_px, double across_run,
                                           const std::optional<Eigen::Vector2d>& right_px_hint,
                                           const Eigen::Vector3d& gripper_m);

// The garment's lowest tip: the left image's lowest_tip_point, matched in the right image as
// above (the right image's own lowest tip when it lies on the same row, ±2 px, left of the left
// one: a single lowest tip; otherwise the run on that row, since a garment with two tips at
// about the same height has a different lowest pixel in each image). Errors for no garment in
// the left image or a garment reaching its bottom row (the lowest point is out of view).
Result<HangPointReading> locate_lowest_point(const StereoRig& rig, const EyeMasks& left,
                                             const EyeMasks& right,
                                             const Eigen::Vector3d& gripper_m);

}  // namespace unfurl::vision
