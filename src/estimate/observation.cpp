#include "unfurl/estimate/observation.hpp"

#include "unfurl/core/strings.hpp"
#include "unfurl/vision/contour.hpp"

namespace unfurl::estimate {

std::vector<vision::MaskRegion> gripper_regions(const vision::PinholeCamera& camera,
                                                std::span<const Eigen::Isometry3d> tool_poses,
                                                const GripperShape& shape) {
  std::vector<vision::MaskRegion> regions;
  for (const auto& pose : tool_poses) {
    const Eigen::Vector3d approach = pose.linear().col(2);
    const Eigen::Vector3d tip = pose.translation() + shape.ahead_m * approach;
    const Eigen::Vector3d back = pose.translation() - shape.behind_m * approach;
    if (auto capsule = vision::project_capsule(camera, tip, back, shape.radius_m)) {
      regions.push_back(*capsule);
    }
  }
  return regions;
}

Result<vision::HeightMeasurement> observe_height(const vision::PinholeCamera& camera,
                                                 const cv::Mat3b& frame,
                                                 const Eigen::Isometry3d& holding,
                                                 std::span<const Eigen::Isometry3d> others,
                                                 const FrameOptions& options) {
  std::vector<Eigen::Isometry3d> poses{holding};
  poses.insert(poses.end(), others.begin(), others.end());
  const auto regions = gripper_regions(camera, poses, options.gripper);
  const cv::Mat1b mask = vision::segment_garment(frame, options.segmentation, regions);
  auto height = vision::measure_hanging_height(camera, mask, holding.translation());
  if (!height) return Error{cat("height observation: ", height.error().message)};
  return height;
}

vision::EyeMasks hang_point_masks(const vision::PinholeCamera& camera, const cv::Mat3b& frame,
                                  std::span<const Eigen::Isometry3d> tool_poses,
                                  const FrameOptions& options) {
  const auto regions = gripper_regions(camera, tool_poses, options.gripper);
  vision::SegmentationOptions unshaved = options.segmentation;
  unshaved.blur_px = 1;
  unshaved.open_px = 1;
  return {vision::segment_garment(frame, options.segmentation, regions),
          vision::segment_garment(frame, unshaved, regions)};
}

Result<HeightReading> observe_height_reading(const HeadFrames& frames,
                                             const Eigen::Isometry3d& holding,
                                             std::span<const Eigen::Isometry3d> others,
                                             const FrameOptions& options) {
  if (!frames.right_camera || frames.right.empty()) {
    auto single = observe_height(frames.left_camera, frames.left, holding, others, options);
    if (!single) return single.error();
    return HeightReading{*single, std::nullopt};
  }
  std::vector<Eigen::Isometry3d> poses{holding};
  poses.insert(poses.end(), others.begin(), others.end());
  const vision::StereoRig rig{frames.left_camera, *frames.right_camera};
  // The left eye's opened mask is observe_height's own segmentation: segmented once for both.
  const vision::EyeMasks left = hang_point_masks(rig.left, frames.left, poses, options);
  auto single = vision::measure_hanging_height(rig.left, left.opened, holding.translation());
  if (!single) return Error{cat("height observation: ", single.error().message)};
  HeightReading reading{*single, std::nullopt};
  auto lowest = vision::locate_lowest_point(
      rig, left, hang_point_masks(rig.right, frames.right, poses, options), holding.translation());
  if (lowest && lowest->triangulated) {
    reading.stereo_height_m = holding.translation().z() - lowest->point_m.z();
  }
  return reading;
}

Result<TwoGripperView> observe_two_gripper_view(const vision::PinholeCamera& camera,
                                                const cv::Mat3b& frame,
                                                const Eigen::Isometry3d& left_tool,
                                                const Eigen::Isometry3d& right_tool,
                                                const EstimatorParameters& parameters,
                                                const FrameOptions& options) {
  TwoGripperView view;
  view.camera = camera;
  view.left_gripper_m = left_tool.translation();
  view.right_gripper_m = right_tool.translation();
  const std::array<Eigen::Isometry3d, 2> poses{left_tool, right_tool};
  view.exclude = gripper_regions(camera, poses, options.gripper);
  const cv::Mat1b mask = vision::segment_garment(frame, options.segmentation, view.exclude);
  auto contour_options = contour_options_for(view, parameters);
  if (!contour_options) return contour_options.error();
  auto contour = vision::extract_contour(mask, *contour_options);
  if (!contour) return Error{cat("two-gripper view: ", contour.error().message)};
  view.observed_px = std::move(contour).value();
  return view;
}

}  // namespace unfurl::estimate
