#include "unfurl/vision/hang_point.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "unfurl/vision/silhouette.hpp"

namespace unfurl::vision {
namespace {

// A rectified pair 9 cm apart at `centre_m` (the left eye), looking at `target_m` with world z up
// in the image: the head ~0.45 m in front of a hang and above it, looking down, as at unfurld's
// hang.
StereoRig rig_looking_at(const Eigen::Vector3d& centre_m, const Eigen::Vector3d& target_m) {
  const Eigen::Vector3d forward = (target_m - centre_m).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = forward.cross(right);
  StereoRig rig;
  Eigen::Matrix3d rotation;
  rotation << right, down, forward;
  rig.left.world_from_camera.linear() = rotation;
  rig.left.world_from_camera.translation() = centre_m;
  rig.right = rig.left;
  rig.right.world_from_camera.translation() = centre_m + 0.09 * right;
  return rig;
}

// A garment reduced to one triangle hanging from just below the gripper: a 0.3 m top edge across
// the line of sight and a single tip at `tip_m`.
struct HangingTriangle {
  Eigen::Matrix3Xd positions_m{3, 3};
  std::vector<std::array<int, 3>> triangles{{0, 1, 2}};
};

HangingTriangle triangle_to(const Eigen::Vector3d& gripper_m, const Eigen::Vector3d& tip_m) {
  HangingTriangle t;
  t.positions_m.col(0) = gripper_m + Eigen::Vector3d(0, 0.15, -0.02);
  t.positions_m.col(1) = gripper_m + Eigen::Vector3d(0, -0.15, -0.02);
  t.positions_m.col(2) = tip_m;
  return t;
}

EyeMasks masks_of(const PinholeCamera& camera, const HangingTriangle& t) {
  const cv::Mat1b mask = render_silhouette(camera, t.positions_m, t.triangles);
  return {mask, mask};
}

const Eigen::Vector3d kGripper(0.6, 0.0, 1.5);
const StereoRig kRig = rig_looking_at({0.15, 0.0, 1.6}, {0.6, 0.0, 1.15});

// The lowest point of the triangle hanging from kGripper down to `tip_m`, seen by both eyes.
Result<HangPointReading> lowest_of_triangle_to(const Eigen::Vector3d& tip_m) {
  const auto t = triangle_to(kGripper, tip_m);
  return locate_lowest_point(kRig, masks_of(kRig.left, t), masks_of(kRig.right, t), kGripper);
}

TEST(LocateLowestPoint, ATipInTheGrippersPlaneIsTriangulatedWhereItIs) {
  const Eigen::Vector3d tip(0.6, 0.05, 0.9);
  auto reading = lowest_of_triangle_to(tip);
  ASSERT_TRUE(reading) << reading.error().message;
  EXPECT_TRUE(reading->triangulated);
  // A pixel's rounding at ~0.9 m is ~3 mm across and ~1.5 cm along the ray (f b / z² per px).
  EXPECT_LT((reading->point_m - tip).norm(), 0.02) << reading->point_m.transpose();
  EXPECT_LT(reading->right_px.x(), reading->left_px.x());
}

TEST(LocateLowestPoint, ATipInFrontOfThePlaneIsFoundWhereThePlaneGuessMissesIt) {
  // The tip swung 0.15 m towards the camera: its ray meets the gripper's plane ~0.2 m too low,
  // the single camera's error (vision::measure_hanging_height); the stereo point does not have it.
  const Eigen::Vector3d tip(0.45, 0.0, 0.95);
  auto reading = lowest_of_triangle_to(tip);
  ASSERT_TRUE(reading) << reading.error().message;
  ASSERT_TRUE(reading->triangulated);
  EXPECT_LT(std::abs(reading->point_m.z() - tip.z()), 0.02) << reading->point_m.transpose();
  const auto guess =
      intersect(kRig.left.ray(reading->left_px), Plane{kGripper, Eigen::Vector3d(-1, 0, 0)});
  ASSERT_TRUE(guess);
  EXPECT_LT(guess->z(), tip.z() - 0.1) << guess->transpose();
}

TEST(LocateLowestPoint, WithoutTheGarmentInTheRightImageItFallsBackToTheGrippersPlane) {
  const Eigen::Vector3d tip(0.6, 0.05, 0.9);
  const auto t = triangle_to(kGripper, tip);
  const cv::Mat1b nothing(kRig.right.height, kRig.right.width, uchar(0));
  auto reading = locate_lowest_point(kRig, masks_of(kRig.left, t), {nothing, nothing}, kGripper);
  ASSERT_TRUE(reading) << reading.error().message;
  EXPECT_FALSE(reading->triangulated);
  EXPECT_LT(reading->right_px.x(), 0);
  // On the gripper's plane (normal: towards the camera, horizontally), near the tip.
  EXPECT_NEAR(reading->point_m.x(), kGripper.x(), 1e-9);
  EXPECT_LT((reading->point_m - tip).norm(), 0.02);
}

TEST(LocateLowestPoint, ARightImageMatchWithoutDisparityIsRefused) {
  // The right image's garment shifted 80 px right: the only run on the left tip's row lies right
  // of the left pixel (negative disparity, a point behind the cameras), so the plane guess stands.
  const Eigen::Vector3d tip(0.6, 0.05, 0.9);
  const auto t = triangle_to(kGripper, tip);
  EyeMasks right = masks_of(kRig.right, t);
  cv::Mat1b shifted(right.opened.size(), uchar(0));
  right.opened(cv::Rect(0, 0, 560, shifted.rows))
      .copyTo(shifted(cv::Rect(80, 0, 560, shifted.rows)));
  auto reading = locate_lowest_point(kRig, masks_of(kRig.left, t), {shifted, shifted}, kGripper);
  ASSERT_TRUE(reading) << reading.error().message;
  EXPECT_FALSE(reading->triangulated);
}

TEST(LocateLowestPoint, NoGarmentOrOneOutOfViewIsAnError) {
  const cv::Mat1b nothing(kRig.left.height, kRig.left.width, uchar(0));
  auto empty = locate_lowest_point(kRig, {nothing, nothing}, {nothing, nothing}, kGripper);
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("no garment in the left image"), std::string::npos);
  // A tip below the image's bottom edge.
  auto cut = lowest_of_triangle_to({0.6, 0.0, -2.0});
  ASSERT_FALSE(cut);
  EXPECT_NE(cut.error().message.find("out of view"), std::string::npos) << cut.error().message;
}

TEST(LocateHangPoint, APointPartWayDownTheClothIsTriangulatedOnItsRow) {
  // A point on the triangle's left half, 0.2 m below the top, chosen by its left pixel and where
  // across its row's run it lies: the right image's match on the same row, as far across.
  const Eigen::Vector3d tip(0.6, 0.0, 0.9);
  const auto t = triangle_to(kGripper, tip);
  const EyeMasks left = masks_of(kRig.left, t), right = masks_of(kRig.right, t);
  const Eigen::Vector3d point(0.6, 0.06, 1.28);
  const Eigen::Vector2d left_px = kRig.left.project(point)->array().round();
  const auto runs = row_runs(left.unshaved, int(left_px.y()));
  ASSERT_EQ(runs.size(), 1u);
  const double across = (left_px.x() - runs[0].first) / (runs[0].last - runs[0].first);
  auto reading = locate_hang_point(kRig, right.unshaved, left_px, across, std::nullopt, kGripper);
  ASSERT_TRUE(reading) << reading.error().message;
  ASSERT_TRUE(reading->triangulated);
  EXPECT_LT((reading->point_m - point).norm(), 0.02) << reading->point_m.transpose();
}

TEST(LocateHangPoint, ACameraStraightAboveTheGripperIsAnError) {
  const StereoRig above = rig_looking_at({0.6, 0.0, 2.0}, {0.61, 0.0, 1.0});
  const cv::Mat1b nothing(above.right.height, above.right.width, uchar(0));
  auto reading = locate_hang_point(above, nothing, {320, 240}, 0.5, std::nullopt, kGripper);
  ASSERT_FALSE(reading);
  EXPECT_NE(reading.error().message.find("above the gripper"), std::string::npos);
}

}  // namespace
}  // namespace unfurl::vision
