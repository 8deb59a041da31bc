// From a camera frame and the grippers' poses to the estimator's observations: the held
// garment's height (§IV-B) and the two-gripper view (§IV-C). The daemon and the evaluation both
// come through here, so the estimator sees frames exactly one way.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/estimate/contour_update.hpp"
#include "unfurl/estimate/estimator_parameters.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/hang_point.hpp"
#include "unfurl/vision/mask_region.hpp"
#include "unfurl/vision/measure.hpp"
#include "unfurl/vision/segmentation.hpp"

namespace unfurl::estimate {

// A gripper's palm and fingers as the camera sees them: a capsule from just past the tool point
// back along the approach axis (tool z). PR2 parallel-jaw gripper: fingers ~9 cm long, palm and
// fingers within ~3 cm of the axis.
struct GripperShape {
  double ahead_m = 0.01;   // beyond the tool point, towards what it grasps
  double behind_m = 0.09;  // back from the tool point
  double radius_m = 0.035;
};

// The image regions the grippers at `tool_poses` cover (those in front of the camera).
std::vector<vision::MaskRegion> gripper_regions(const vision::PinholeCamera& camera,
                                                std::span<const Eigen::Isometry3d> tool_poses,
                                                const GripperShape& shape = {});

struct FrameOptions {
  vision::SegmentationOptions segmentation;
  GripperShape gripper;
};

// The height of a garment held by the gripper at `holding` (the other gripper, if in view, is
// masked out too). Errors from segmentation or measurement name the cause.
Result<vision::HeightMeasurement> observe_height(const vision::PinholeCamera& camera,
                                                 const cv::Mat3b& frame,
                                                 const Eigen::Isometry3d& holding,
                                                 std::span<const Eigen::Isometry3d> others = {},
                                                 const FrameOptions& options = {});

// One eye's masks for the hang points (vision::locate_lowest_point), the grippers at
// `tool_poses` masked out: the segmentation of `options`, and the same with a 1-px blur and
// opening, since the full ones shave ~1 cm off a sharp tip at the hang's distance
// (vision::lowest_tip_point), the jaws' half-width.
vision::EyeMasks hang_point_masks(const vision::PinholeCamera& camera, const cv::Mat3b& frame,
                                  std::span<const Eigen::Isometry3d> tool_poses,
                                  const FrameOptions& options = {});

// The head's frames of one moment: the left eye's always, the right eye's where it was kept
// (observation files before 2026-12-22 have the left eye only).
struct HeadFrames {
  vision::PinholeCamera left_camera;
  cv::Mat3b left;
  std::optional<vision::PinholeCamera> right_camera;
  cv::Mat3b right;  // empty without right_camera
};

// A one-gripper hang's height read two ways. Where unfurld hangs a garment the head looks down
// at it, and the single camera (observe_height) reads long: cloth nearer the camera than the
// gripper's plane projects onto it too low. The two eyes' lowest tip, triangulated, reads short:
// the lowest point in space is hidden behind the cloth. Their mean errs least (unfurl-fit
// --labels, 81 training heights at unfurld's hang: sd 70 mm against 110 and 93 mm), and is what
// the estimator is fitted on and reads; the single camera's alone where no stereo point was
// found or triangulated.
struct HeightReading {
  vision::HeightMeasurement single;
  std::optional<double> stereo_height_m;  // the holding gripper's z − the triangulated tip's z
  double height_m() const {
    return stereo_height_m ? 0.5 * (single.height_m + *stereo_height_m) : single.height_m;
  }
};

// Whether the estimator applies `reading` (EstimatorParameters::height_requires_stereo).
inline bool height_reading_applies(const HeightReading& reading,
                                   const EstimatorParameters& parameters) {
  return reading.stereo_height_m.has_value() || !parameters.height_requires_stereo;
}

Result<HeightReading> observe_height_reading(const HeadFrames& frames,
                                             const Eigen::Isometry3d& holding,
                                             std::span<const Eigen::Isometry3d> others = {},
                                             const FrameOptions& options = {});

// The two-gripper view: the garment's contour from the left gripper to the right one,
// parameters.contour_points points, with the regions masked out that predicted silhouettes must
// lose too.
Result<TwoGripperView> observe_two_gripper_view(const vision::PinholeCamera& camera,
                                                const cv::Mat3b& frame,
                                                const Eigen::Isometry3d& left_tool,
                                                const Eigen::Isometry3d& right_tool,
                                                const EstimatorParameters& parameters,
                                                const FrameOptions& options = {});

}  // namespace unfurl::estimate
