#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "test_camera.hpp"
#include "unfurl/vision/measure.hpp"

namespace unfurl::vision {
namespace {

using testing::head_calibration;

TEST(Triangulate, ExactPixelsGiveThePointBack) {
  const StereoRig& rig = head_calibration().stereo;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> y(-0.3, 0.3), z(0.8, 1.5);
  for (int i = 0; i < 100; ++i) {
    // About 1 m from the cameras (the accuracy figure is 1 mm at 1 m).
    const Eigen::Vector3d point(0.75, y(rng), z(rng));
    auto result = triangulate(rig, *rig.left.project(point), *rig.right.project(point));
    ASSERT_TRUE(result) << result.error().message;
    EXPECT_LT((result->point_m - point).norm(), 1e-3) << point.transpose();
    EXPECT_LT(result->reprojection_error_px, 1e-6);
  }
}

TEST(Triangulate, PixelNoiseGivesTheExpectedDepthError) {
  const StereoRig& rig = head_calibration().stereo;
  const PinholeCamera& left = rig.left;
  std::mt19937 rng(12);
  std::normal_distribution<double> noise_px(0, 0.5);
  std::uniform_real_distribution<double> y(-0.3, 0.3), z(0.8, 1.5);
  std::vector<double> errors, lateral_errors;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d point(0.75, y(rng), z(rng));
    const Eigen::Vector2d noise_l(noise_px(rng), noise_px(rng));
    const Eigen::Vector2d noise_r(noise_px(rng), noise_px(rng));
    auto result =
        triangulate(rig, *left.project(point) + noise_l, *rig.right.project(point) + noise_r);
    ASSERT_TRUE(result) << result.error().message;
    const Eigen::Vector3d error = result->point_m - point;
    const Eigen::Vector3d axis = left.world_from_camera.linear().col(2);
    const double depth = (point - left.centre_m()).dot(axis);
    // Depth error of a rectified pair: z² / (f b) per pixel of disparity error (σ √2 here).
    const double predicted = depth * depth / (left.fx * rig.baseline_m()) * 0.5 * std::sqrt(2.0);
    errors.push_back(std::abs(error.dot(axis)) / predicted);
    // Depth errors run along the viewing ray from the rig's midpoint; across it they are small.
    const Eigen::Vector3d along =
        (point - (left.centre_m() + rig.right.centre_m()) / 2).normalized();
    lateral_errors.push_back((error - error.dot(along) * along).norm());
    // The optimum's reprojection error is about one noise σ, not more.
    EXPECT_LT(result->reprojection_error_px, 2.5);
  }
  // Normalised depth errors are |N(0, 1)|: median 0.674. Allow sampling slack.
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  const double median = errors[errors.size() / 2];
  EXPECT_GT(median, 0.5);
  EXPECT_LT(median, 0.85);
  // Across the view the error is far smaller (z/f per pixel ≈ 2 mm at 1 m).
  std::nth_element(lateral_errors.begin(), lateral_errors.begin() + lateral_errors.size() / 2,
                   lateral_errors.end());
  EXPECT_LT(lateral_errors[lateral_errors.size() / 2], 0.004);
}

TEST(Triangulate, RefinementBeatsTheLinearSolutionOnReprojectionError) {
  // With noise, the refined point reprojects no worse than the exact point does: it is the
  // least-squares optimum.
  const StereoRig& rig = head_calibration().stereo;
  std::mt19937 rng(13);
  std::normal_distribution<double> noise_px(0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d point(0.6, 0.1, 1.2);
    const Eigen::Vector2d l =
        *rig.left.project(point) + Eigen::Vector2d(noise_px(rng), noise_px(rng));
    const Eigen::Vector2d r =
        *rig.right.project(point) + Eigen::Vector2d(noise_px(rng), noise_px(rng));
    auto result = triangulate(rig, l, r);
    ASSERT_TRUE(result);
    const double truth_error = std::sqrt(((*rig.left.project(point) - l).squaredNorm() +
                                          (*rig.right.project(point) - r).squaredNorm()) /
                                         2);
    EXPECT_LE(result->reprojection_error_px, truth_error + 1e-9);
  }
}

TEST(Triangulate, NoDisparityIsAnError) {
  const StereoRig& rig = head_calibration().stereo;
  // The same pixel in both images of a rectified pair: rays parallel, point at infinity.
  auto result = triangulate(rig, Eigen::Vector2d(300, 200), Eigen::Vector2d(300, 200));
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("parallel"), std::string::npos) << result.error().message;
}

TEST(Triangulate, NegativeDisparityIsAnError) {
  const StereoRig& rig = head_calibration().stereo;
  // The right image point to the right of the left one: the rays meet behind the cameras.
  auto result = triangulate(rig, Eigen::Vector2d(300, 200), Eigen::Vector2d(340, 200));
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("behind"), std::string::npos) << result.error().message;
}

}  // namespace
}  // namespace unfurl::vision
