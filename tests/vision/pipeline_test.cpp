// Observed and predicted contours of the same configuration agree: a frame made from a mesh
// (painted on green, grippers drawn over it, noise and blur) goes through segment_garment and
// extract_contour; the mesh itself goes through predict_contour with the same exclusion regions.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "test_camera.hpp"
#include "unfurl/vision/segmentation.hpp"
#include "unfurl/vision/silhouette.hpp"

namespace unfurl::vision {
namespace {

using testing::head_calibration;

TEST(ObservedAndPredictedContours, AgreePointByPoint) {
  const PinholeCamera& camera = head_calibration().stereo.left;
  // A 0.5 × 0.6 m sheet hanging between grippers 0.5 m apart, sagging and waving out of plane.
  const int nx = 20, ny = 24;
  Eigen::Matrix3Xd positions(3, (nx + 1) * (ny + 1));
  std::vector<std::array<int, 3>> triangles;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const double s = 0.5 * i / nx, t = 0.6 * j / ny;  // t: down from the top edge
      const double sag = 0.08 * std::sin(M_PI * s / 0.5) * (t / 0.6 + 0.2);
      positions.col(j * (nx + 1) + i) << 0.6 + 0.03 * std::sin(9 * t + 5 * s), 0.25 - s,
          1.4 - t - (j > 0 ? sag : 0.0);
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      triangles.push_back({a, b, d});
      triangles.push_back({a, d, c});
    }
  }
  const Eigen::Vector3d left_gripper(0.6, 0.25, 1.4), right_gripper(0.6, -0.25, 1.4);
  const std::vector<MaskRegion> exclude = {*project_ball(camera, left_gripper, 0.035),
                                           *project_ball(camera, right_gripper, 0.035)};

  // The "camera frame": garment colour where the mesh is, grippers over it, then blur and noise.
  const cv::Mat1b silhouette = render_silhouette(camera, positions, triangles);
  cv::Mat3b frame(silhouette.size(), cv::Vec3b(60, 150, 70));
  frame.setTo(cv::Scalar(70, 60, 180), silhouette);
  for (const Eigen::Vector3d& gripper : {left_gripper, right_gripper}) {
    const Eigen::Vector2d centre = *camera.project(gripper);
    cv::circle(frame, cv::Point(static_cast<int>(centre.x()), static_cast<int>(centre.y())), 14,
               cv::Scalar(50, 50, 55), cv::FILLED);
  }
  cv::GaussianBlur(frame, frame, cv::Size(5, 5), 0);
  cv::Mat noise(frame.size(), CV_16SC3);
  cv::RNG rng(2011);
  rng.fill(noise, cv::RNG::NORMAL, 0, 8);
  cv::Mat noisy;
  frame.convertTo(noisy, CV_16SC3);
  noisy += noise;
  noisy.convertTo(frame, CV_8UC3);

  ContourOptions options;
  options.points = 120;
  options.start_px = *camera.project(left_gripper);
  options.end_px = *camera.project(right_gripper);
  auto observed = extract_contour(segment_garment(frame, SegmentationOptions{}, exclude), options);
  auto predicted = predict_contour(camera, positions, triangles, options, exclude);
  ASSERT_TRUE(observed) << observed.error().message;
  ASSERT_TRUE(predicted) << predicted.error().message;
  ASSERT_EQ(observed->size(), predicted->size());
  double sum = 0, worst = 0;
  for (size_t i = 0; i < observed->size(); ++i) {
    const double distance = ((*observed)[i] - (*predicted)[i]).norm();
    sum += distance;
    worst = std::max(worst, distance);
  }
  EXPECT_LT(sum / observed->size(), 1.2);  // measured 0.76 px
  EXPECT_LT(worst, 3.0);                   // measured 1.6 px
  // Both run from the left gripper round the bottom to the right one.
  EXPECT_LT(observed->front().x(), observed->back().x());
  EXPECT_GT((*observed)[60].y(), options.start_px.y() + 100);
}

}  // namespace
}  // namespace unfurl::vision
