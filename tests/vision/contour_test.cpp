#include "unfurl/vision/contour.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "unfurl/vision/segmentation.hpp"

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
  options.gripper_zone_px = 0;                 // open exactly at the nearest points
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
  options.gripper_zone_px = 0;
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
  options.gripper_zone_px = 0;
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

TEST(ExtractContour, GripperZoneSkipsTheExclusionNotch) {
  // The grippers hold the top corners and were masked out: circles of radius 15 px cut from the
  // corners. All notch points are ~15 px from the gripper, so the nearest one is arbitrary; the
  // contour opens where it leaves the notch down the left side and ends where it enters the
  // right notch, whatever the exact gripper point.
  cv::Mat1b mask = rectangle_mask();
  cv::circle(mask, cv::Point(100, 50), 15, cv::Scalar(0), cv::FILLED);
  cv::circle(mask, cv::Point(299, 50), 15, cv::Scalar(0), cv::FILLED);
  std::vector<Eigen::Vector2d> fronts, backs;
  for (double dx : {-1.0, 0.0, 1.0}) {
    for (double dy : {-1.0, 0.0, 1.0}) {
      ContourOptions options;
      options.start_px = Eigen::Vector2d(100 + dx, 50 + dy);
      options.end_px = Eigen::Vector2d(299 + dx, 50 + dy);
      auto contour = extract_contour(mask, options);
      ASSERT_TRUE(contour) << contour.error().message;
      fronts.push_back(contour->front());
      backs.push_back(contour->back());
      EXPECT_NEAR(contour->front().x(), 100, 0.5);
      EXPECT_GT(contour->front().y(), 64);
      EXPECT_LT(contour->front().y(), 70);
      EXPECT_NEAR(contour->back().x(), 299, 0.5);
      EXPECT_GT(contour->back().y(), 64);
      EXPECT_LT(contour->back().y(), 70);
      // Nothing of the notches or the top edge is in the open contour.
      for (const auto& point : *contour) EXPECT_GT(point.y(), 60);
    }
  }
  for (const auto& front : fronts) EXPECT_LT((front - fronts[4]).norm(), 2.0);
  for (const auto& back : backs) EXPECT_LT((back - backs[4]).norm(), 2.0);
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
  options.gripper_zone_px = 0;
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

TEST(NearestOnRow, TakesThePixelItselfInsideARunAndAnInsetEndOutside) {
  cv::Mat1b mask = cv::Mat1b::zeros(20, 100);
  mask.row(10).colRange(10, 31).setTo(255);  // run [10, 30]
  mask.row(10).colRange(60, 63).setTo(255);  // run [60, 62], narrower than twice the inset
  const auto runs = row_runs(mask, 10);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].first, 10);
  EXPECT_EQ(runs[0].last, 30);
  EXPECT_EQ(runs[1].width(), 3);
  EXPECT_TRUE(row_runs(mask, 3).empty());
  EXPECT_TRUE(row_runs(mask, 25).empty());
  // Inside the wide run: the pixel itself.
  auto inside = nearest_on_row(mask, Eigen::Vector2d(20, 10.2), 4);
  ASSERT_TRUE(inside);
  EXPECT_DOUBLE_EQ(inside->px.x(), 20);
  EXPECT_DOUBLE_EQ(inside->px.y(), 10);
  EXPECT_EQ(inside->run.first, 10);
  // Left of it and near its edge: 4 px inside the nearer end.
  auto left = nearest_on_row(mask, Eigen::Vector2d(2, 10), 4);
  ASSERT_TRUE(left);
  EXPECT_DOUBLE_EQ(left->px.x(), 14);
  auto edge = nearest_on_row(mask, Eigen::Vector2d(29, 10), 4);
  ASSERT_TRUE(edge);
  EXPECT_DOUBLE_EQ(edge->px.x(), 26);
  // Nearer the narrow run: its middle.
  auto narrow = nearest_on_row(mask, Eigen::Vector2d(70, 10), 4);
  ASSERT_TRUE(narrow);
  EXPECT_DOUBLE_EQ(narrow->px.x(), 61);
  EXPECT_EQ(narrow->run.first, 60);
  // A row without garment, or outside the image: nothing.
  EXPECT_FALSE(nearest_on_row(mask, Eigen::Vector2d(20, 5), 4));
  EXPECT_FALSE(nearest_on_row(mask, Eigen::Vector2d(20, -3), 4));
}

// A garment tip pointing down (40° at the apex, 400 px) on the green background: the
// segmentation's opening shaves it; lowest_tip_point finds it again in the unopened mask.
TEST(LowestTipPoint, FindsTheTipTheOpeningShaved) {
  cv::Mat3b frame(480, 640, cv::Vec3b(40, 160, 40));
  const double half_width = 200 * std::tan(20.0 * std::numbers::pi / 180);
  const std::vector<cv::Point> tip = {{320, 400},
                                      {static_cast<int>(320 + half_width), 200},
                                      {static_cast<int>(320 - half_width), 200}};
  cv::fillConvexPoly(frame, tip, cv::Scalar(230, 230, 230), cv::LINE_8);
  const cv::Mat1b opened = segment_garment(frame, {}, {});
  SegmentationOptions without_opening;
  without_opening.open_px = 1;
  without_opening.blur_px = 1;  // the blur, too, rounds a tip off
  const cv::Mat1b unopened = segment_garment(frame, without_opening, {});
  const auto shaved = lowest_mask_point(opened);
  ASSERT_TRUE(shaved);
  EXPECT_LT(shaved->y(), 400 - 4) << shaved->y();  // what the opening takes off a 40° tip
  const auto found = lowest_tip_point(opened, unopened);
  ASSERT_TRUE(found);
  EXPECT_LE((*found - Eigen::Vector2d(320, 400)).norm(), 2.0) << found->transpose();
  // A speck below the tip, not joined to it, is not the tip (the unopened mask keeps it when it
  // is given one).
  cv::Mat1b specked = unopened.clone();
  specked(int(found->y()) + 5, 320) = 255;
  const auto still = lowest_tip_point(opened, specked);
  ASSERT_TRUE(still);
  EXPECT_EQ(still->y(), found->y());
  EXPECT_FALSE(lowest_tip_point(cv::Mat1b::zeros(10, 10), cv::Mat1b::zeros(10, 10)));
}

}  // namespace
}  // namespace unfurl::vision
