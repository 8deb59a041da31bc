#include "unfurl/vision/render.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace unfurl::vision {
namespace {

// A 0.4 × 0.3 m square in the vertical plane x = 0 (two triangles), seen along −x.
Eigen::Matrix3Xd square() {
  Eigen::Matrix3Xd p(3, 4);
  p << 0, 0, 0, 0,           //
      -0.2, 0.2, 0.2, -0.2,  //
      0.0, 0.0, 0.3, 0.3;
  return p;
}
const std::vector<std::array<int, 3>> kTriangles = {{0, 1, 2}, {0, 2, 3}};
const cv::Vec3b kBackground(60, 150, 70);

TEST(RenderView, ClothCoversItsProjectionAndNothingElse) {
  ViewOptions options;
  const cv::Mat image = render_view(square(), kTriangles, {}, options);
  ASSERT_EQ(image.cols, options.width_px);
  ASSERT_EQ(image.rows, options.height_px);
  // The square fills the centre of the picture; the left and right margins stay background.
  EXPECT_NE(image.at<cv::Vec3b>(image.rows / 2 + 12, image.cols / 2), kBackground);
  EXPECT_EQ(image.at<cv::Vec3b>(image.rows / 2, 5), kBackground);
  EXPECT_EQ(image.at<cv::Vec3b>(image.rows / 2, image.cols - 5), kBackground);
}

TEST(RenderView, MarkersAreDrawnWhereTheGrippersAre) {
  ViewOptions options;
  const Marker gripper{Eigen::Vector3d(0, 0, 0.3), cv::Scalar(0, 0, 255), ""};
  const cv::Mat with = render_view(square(), kTriangles, {gripper}, options);
  const cv::Mat without = render_view(square(), kTriangles, {}, options);
  cv::Mat difference;
  cv::absdiff(with, without, difference);
  cv::Mat changed;
  cv::cvtColor(difference, changed, cv::COLOR_BGR2GRAY);
  // The marker changes pixels, all of them in the upper part of the picture (z = 0.3 is the top).
  cv::Mat mask = changed > 0;
  ASSERT_GT(cv::countNonZero(mask), 20);
  const cv::Rect box = cv::boundingRect(mask);
  EXPECT_LT(box.y + box.height, with.rows / 3);
}

TEST(RenderValueMap, ColoursFollowTheValue) {
  Eigen::Matrix3Xd rest(3, 4);
  rest << 0, 1, 1, 0, 0, 0, 1, 1, 0, 0, 0, 0;
  Eigen::VectorXd low = Eigen::VectorXd::Zero(4), high = Eigen::VectorXd::Ones(4);
  high[0] = 0;  // keep a range so both maps use the full colour bar
  low[2] = 1;
  const cv::Mat a = render_value_map(rest, kTriangles, low, {}, "a", "m");
  const cv::Mat b = render_value_map(rest, kTriangles, high, {}, "b", "m");
  ASSERT_EQ(a.size(), b.size());
  cv::Mat difference;
  cv::absdiff(a, b, difference);
  EXPECT_GT(cv::countNonZero(difference.reshape(1) > 30), 1000);
}

TEST(WritePng, WritesAReadableImageOrSaysWhyNot) {
  const cv::Mat image = render_view(square(), kTriangles, {}, ViewOptions{});
  const std::string path = std::filesystem::temp_directory_path() / "unfurl-render-test.png";
  ASSERT_TRUE(write_png(path, image));
  const cv::Mat back = cv::imread(path);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.size(), image.size());
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);
  std::filesystem::remove(path);
  auto failed = write_png("/nonexistent-unfurl/x.png", image);
  ASSERT_FALSE(failed);
  EXPECT_NE(failed.error().message.find("/nonexistent-unfurl/x.png"), std::string::npos);
}

}  // namespace
}  // namespace unfurl::vision
