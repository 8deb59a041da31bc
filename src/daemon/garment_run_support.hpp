// Small conversions shared by the files of GarmentRunSteps (garment_run_steps.cpp,
// reconfigure_step.cpp); not part of the daemon's interface.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "unfurl/estimate/transition.hpp"
#include "unfurl/hw/can_protocol.hpp"
#include "unfurl/hw/stereo_frame.hpp"
#include "unfurl/robot/reach.hpp"
#include "unfurl/robot/robot_model.hpp"

namespace unfurl::daemon::run_support {

inline constexpr double kCarrySpeed_rad_s = 1.5;
inline constexpr double kApproachSpeed_rad_s = 0.5;
// A two-handed carry whose joint-space line parts the grippers by more than this goes the
// straight way (GarmentRunSteps::move_arms): a cloth held taut gives newtons at 4% past it
// (ClothWorld.SpreadTautTheClothPullsTheGrippersTogether).
inline constexpr double kMaxCarryParting_m = 0.005;
// The straight way's waypoints this far apart (then 2 cm where that fails).
inline constexpr double kStraightStep_m = 0.05;
inline constexpr double kPreGraspHeight_m = 0.12;  // above a table grasp
// Wrist turns about the vertical for a grasp from above, in the order tried: jaws along the
// table's depth first; a point near the far corners or across the centre line is reached only
// turned (the demo's restart heap at (0.77, 0.28): 3 mm off at yaw 0; a t-shirt regrasp at
// (0.74, 0.36) by the right arm: 5 mm off at 0 and ±0.5).
inline constexpr double kTableGraspYaws_rad[] = {0.0, 0.5, -0.5, 1.0, -1.0};
// The paper's success test: both grasp points within 5 cm (on the garment) of the meant ones.
inline constexpr double kSameGrasp_m = 0.05;
// How much further out than its park pose an arm swings to clear the other's way (shoulder pan).
inline constexpr double kSwingOut_rad = 0.6;

inline robot::Side robot_side(hw::Side side) {
  return side == hw::Side::left ? robot::Side::left : robot::Side::right;
}
// Whether `side` reaches the table grasp `grasp` and the pose `approach_m` above it, the other
// arm not checked (where the grasp point may move to: grasp targets, the pick-up's heap point).
inline bool reaches_grasp_and_approach(const robot::RobotModel& robot, robot::Side side,
                                       const Eigen::Isometry3d& grasp, double approach_m) {
  Eigen::Isometry3d above = grasp;
  above.translation().z() += approach_m;
  return robot::check_reach(robot, side, grasp, nullptr).reachable &&
         robot::check_reach(robot, side, above, nullptr).reachable;
}
inline hw::Side other(hw::Side side) {
  return side == hw::Side::left ? hw::Side::right : hw::Side::left;
}
inline const char* name_of(hw::Side side) {
  return side == hw::Side::left ? "left" : "right";
}
inline estimate::Gripper estimator_side(hw::Side side) {
  return side == hw::Side::left ? estimate::Gripper::left : estimate::Gripper::right;
}

inline cv::Mat3b to_mat(const hw::RawImage& raw) {
  cv::Mat3b image(raw.height, raw.width);
  if (raw.bgr.size() == static_cast<size_t>(raw.width) * raw.height * 3) {
    std::memcpy(image.data, raw.bgr.data(), raw.bgr.size());
  }
  return image;
}

inline nlohmann::json vec(const Eigen::Vector3d& v) {
  return {std::round(v.x() * 1e4) / 1e4, std::round(v.y() * 1e4) / 1e4,
          std::round(v.z() * 1e4) / 1e4};
}

inline std::optional<Eigen::Vector2d> centroid(const cv::Mat1b& mask) {
  const cv::Moments m = cv::moments(mask, true);
  if (m.m00 < 1) return std::nullopt;
  return Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00);
}

}  // namespace unfurl::daemon::run_support
