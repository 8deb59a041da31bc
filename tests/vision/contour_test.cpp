#include "unfurl/vision/contour.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace unfurl::vision {
namespace {

// A filled rectangle, pixel centres x 100..299, y 50..349.
cv::Mat1b rectangle_mask() {
  cv::Mat1b mask = cv::Mat1b::zeros(480, 640);
  cv::rectangle(mask, cv::Rect(100, 50, 200, 300), cv::Scalar(255), cv::FILLED);
  return mask;
}

std::vector<double> spacings(const Contour& contour, bool closed) {
  std::vector<double> out;
  for (size_t i = 1; i < contour.size(); ++i) out.push_back((contour[i] - contour[i - 1]).norm());
  if (closed) out.push_back((contour.front() - contour.back()).norm());
  return out;
}

TEST(ExtractContour, OpenBetweenTheGrippersRunsDownTheLeftSideFirst) {
  ContourOptions options;
  options.points = 101;
  options.start_px = Eigen::Vector2d(95, 45);  // left gripper, just off the top-left corner
  options.end_px = Eigen::Vector2d(305, 45);   // right gripper, off the top-right corner
  auto contour = extract_contour(rectangle_mask(), options);
  ASSERT_TRUE(contour) << contour.error().message;
  ASSERT_EQ(contour->size(), 101u);
  EXPECT_LT((contour->front() - Eigen::Vector2d(100, 50)).norm(), 1e-9);
  EXPECT_LT((contour->back() - Eigen::Vector2d(299, 50)).norm(), 1e-9);
  // Down the left side, along the bottom, up the right side; the top edge is left out.
  const double length = 299 + 199 + 299;
  // (Samples cut the two corners: at most 2 · spacing · (1 − 1/√2) shorter.)
  EXPECT_LE(contour_length(*contour), length + 1e-9);
  EXPECT_GT(contour_length(*contour), length - 2 * length / 100 * (1 - 1 / std::sqrt(2.0)));
  EXPECT_NEAR((*contour)[1].x(), 100, 1e-9);
  EXPECT_GT((*contour)[1].y(), 50);
  EXPECT_NEAR((*contour)[50].y(), 349, 1e-9);  // the middle sample is on the bottom edge
  EXPECT_NEAR((*contour)[50].x(), 199.5, 1e-6);
  for (const auto& point : *contour) EXPECT_GT(point.y(), 50 - 1e-9);
  // Uniform in arc length: straight stretches have exactly L / (M − 1) between samples.
  for (double spacing : spacings(*contour, false)) {
    EXPECT_LE(spacing, length / 100 + 1e-9);
    EXPECT_GT(spacing, length / 100 / std::sqrt(2.0));  // a sample pair across a corner
  }
}

TEST(ExtractContour, ClosedLoopStartsAtThePointNearestTheLeftGripper) {
  ContourOptions options;
  options.points = 64;
  options.start_px = Eigen::Vector2d(40, 200.25);  // left of the rectangle's left side
  auto contour = extract_contour(rectangle_mask(), options);
  ASSERT_TRUE(contour) << contour.error().message;
  ASSERT_EQ(contour->size(), 64u);
  EXPECT_LT((contour->front() - Eigen::Vector2d(100, 200.25)).norm(), 1e-9);
  // Counter-clockwise on screen: from the left side downwards.
  EXPECT_NEAR((*contour)[1].x(), 100, 1e-9);
  EXPECT_GT((*contour)[1].y(), 200.25);
  const double perimeter = 2 * (199 + 299);
  for (double spacing : spacings(*contour, true)) {
    EXPECT_LE(spacing, perimeter / 64 + 1e-9);
    EXPECT_GT(spacing, perimeter / 64 / std::sqrt(2.0));
  }
}

TEST(ExtractContour, SamplesOfACircleAreEvenlySpaced) {
  cv::Mat1b mask = cv::Mat1b::zeros(480, 640);
  cv::circle(mask, cv::Point(320, 240), 150, cv::Scalar(255), cv::FILLED);
  ContourOptions options;
  options.points = 200;
  options.start_px = Eigen::Vector2d(0, 240);
  auto contour = extract_contour(mask, options);
  ASSERT_TRUE(contour);
  const auto gaps = spacings(*contour, true);
  double mean = 0;
  for (double gap : gaps) mean += gap / gaps.size();
  EXPECT_NEAR(mean, 2 * M_PI * 150 / 200, 0.3);
  for (double gap : gaps) EXPECT_NEAR(gap, mean, 0.02 * mean);
  // Pixel centres of the boundary lie within 0.5 px of r = 150, the simplified polygon within
  // a further simplify_px inside.
  for (const auto& point : *contour) {
    EXPECT_NEAR((point - Eigen::Vector2d(320, 240)).norm(), 150, 1.6);
  }
  // Starts at the leftmost point, then goes down (counter-clockwise on screen).
  EXPECT_NEAR(contour->front().x(), 170, 1.0);
  EXPECT_GT((*contour)[5].y(), 240);
}

TEST(ExtractContour, RawPixelChainIsTheStaircase) {
  // Without simplification arc length follows the 8-connected pixel chain, which is longer
  // on diagonals: the same circle's samples are then visibly uneven (why simplify_px exists).
  cv::Mat1b mask = cv::Mat1b::zeros(480, 640);
  cv::circle(mask, cv::Point(320, 240), 150, cv::Scalar(255), cv::FILLED);
  ContourOptions options;
  options.points = 200;
  options.simplify_px = 0;
  auto contour = extract_contour(mask, options);
  ASSERT_TRUE(contour);
  const auto gaps = spacings(*contour, true);
  const auto [shortest, longest] = std::minmax_element(gaps.begin(), gaps.end());
  EXPECT_GT(*longest / *shortest, 1.08);
}

TEST(ExtractContour, TakesTheLargestBlobsOuterContour) {
  cv::Mat1b mask = rectangle_mask();
  cv::rectangle(mask, cv::Rect(150, 100, 50, 50), cv::Scalar(0), cv::FILLED);    // a hole
  cv::rectangle(mask, cv::Rect(500, 400, 30, 30), cv::Scalar(255), cv::FILLED);  // a speck
  ContourOptions options;
  options.start_px = Eigen::Vector2d(100, 50);
  auto contour = extract_contour(mask, options);
  ASSERT_TRUE(contour);
  for (const auto& point : *contour) {
    EXPECT_TRUE(point.x() < 100.5 || point.x() > 298.5 || point.y() < 50.5 || point.y() > 348.5)
        << point.transpose();
  }
}

TEST(ExtractContour, BadInputsAreErrors) {
  ContourOptions options;
  EXPECT_FALSE(extract_contour(cv::Mat1b(), options));
  auto empty = extract_contour(cv::Mat1b::zeros(480, 640), options);
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("no garment"), std::string::npos);
  options.points = 2;
  EXPECT_FALSE(extract_contour(rectangle_mask(), options));
  options.points = 100;
  options.start_px = Eigen::Vector2d(50, 50);
  options.end_px = Eigen::Vector2d(51, 50);  // both nearest the top-left corner
  auto same = extract_contour(rectangle_mask(), options);
  ASSERT_FALSE(same);
  EXPECT_NE(same.error().message.find("same contour point"), std::string::npos);
}

TEST(LowestMaskPoint, IsTheMiddleOfTheLowestRow) {
  EXPECT_FALSE(lowest_mask_point(cv::Mat1b::zeros(10, 10)));
  cv::Mat1b mask = rectangle_mask();
  mask(400, 10) = 255;
  mask(400, 20) = 255;
  const auto lowest = lowest_mask_point(mask);
  ASSERT_TRUE(lowest);
  EXPECT_EQ(*lowest, Eigen::Vector2d(15, 400));
}

}  // namespace
}  // namespace unfurl::vision
