// From a camera frame and the grippers' poses to the estimator's observations: the held
// garment's height (§IV-B) and the two-gripper view (§IV-C). The daemon and the evaluation both
// come through here, so the estimator sees frames exactly one way.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/estimate/contour_update.hpp"
#include "unfurl/estimate/estimator_parameters.hpp"
#include "unfurl/vision/camera_model.hpp"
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
