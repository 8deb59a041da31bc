#include "unfurl/vision/segmentation.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

namespace unfurl::vision {
namespace {

const cv::Scalar kGreen(60, 150, 70);  // BGR, the render module's background
const cv::Scalar kGripperGrey(55, 55, 60);

// A t-shirt-like outline hanging from two points at the top, in pixels.
std::vector<cv::Point> shirt_outline() {
  return {{220, 90},  {420, 90},  {500, 150}, {470, 190}, {430, 165},
          {440, 400}, {200, 400}, {210, 165}, {170, 190}, {140, 150}};
}

struct Scene {
  cv::Mat3b frame;
  cv::Mat1b truth;                  // the garment minus the excluded regions
  std::vector<MaskRegion> exclude;  // the gripper and the arm, with a margin
};

struct Perturbation {
  std::string name;
  double noise_sigma = 0;   // grey levels
  int blur_px = 0;          // Gaussian kernel, 0 = none
  double gain_left = 1.0;   // brightness at the image's left edge
  double gain_right = 1.0;  // and its right edge (linear between)
};

Scene make_scene(const cv::Scalar& garment_bgr, const Perturbation& perturbation) {
  Scene scene;
  cv::Mat3b clean(480, 640, cv::Vec3b(kGreen[0], kGreen[1], kGreen[2]));
  const std::vector<std::vector<cv::Point>> polygons{shirt_outline()};
  cv::fillPoly(clean, polygons, garment_bgr, cv::LINE_AA);
  // The left gripper holds the top-left corner; its arm comes in from the image's left edge.
  cv::line(clean, cv::Point(0, 60), cv::Point(215, 85), kGripperGrey, 26);
  cv::circle(clean, cv::Point(220, 90), 18, kGripperGrey, cv::FILLED);
  // A grey tool lying on the green elsewhere: not the garment, and not connected to it.
  cv::rectangle(clean, cv::Rect(560, 420, 30, 20), kGripperGrey, cv::FILLED);
  scene.exclude = {CircleRegion{Eigen::Vector2d(220, 90), 22},
                   CapsuleRegion{Eigen::Vector2d(-20, 57), Eigen::Vector2d(215, 85), 16}};

  scene.truth = cv::Mat1b::zeros(480, 640);
  cv::fillPoly(scene.truth, polygons, cv::Scalar(255));
  paint_regions(scene.truth, scene.exclude, 0);

  cv::Mat3f image;
  clean.convertTo(image, CV_32FC3);
  if (perturbation.blur_px > 0) {
    cv::GaussianBlur(image, image, cv::Size(perturbation.blur_px, perturbation.blur_px), 0);
  }
  std::mt19937 rng(99);
  std::normal_distribution<float> noise(0, static_cast<float>(perturbation.noise_sigma));
  for (int row = 0; row < image.rows; ++row) {
    for (int col = 0; col < image.cols; ++col) {
      const double t = col / (image.cols - 1.0);
      const float gain = static_cast<float>(perturbation.gain_left +
                                            t * (perturbation.gain_right - perturbation.gain_left));
      cv::Vec3f& pixel = image(row, col);
      for (int c = 0; c < 3; ++c) {
        pixel[c] = pixel[c] * gain + (perturbation.noise_sigma > 0 ? noise(rng) : 0.0f);
      }
    }
  }
  image.convertTo(scene.frame, CV_8UC3);  // saturates
  return scene;
}

double iou(const cv::Mat1b& a, const cv::Mat1b& b) {
  const int both = cv::countNonZero(a & b);
  const int either = cv::countNonZero(a | b);
  return either == 0 ? 1.0 : static_cast<double>(both) / either;
}

struct Colour {
  std::string name;
  cv::Scalar bgr;
};

class SegmentationOfSyntheticFrames
    : public ::testing::TestWithParam<std::tuple<Colour, Perturbation>> {};

TEST_P(SegmentationOfSyntheticFrames, RecoversTheGarment) {
  const auto& [colour, perturbation] = GetParam();
  const Scene scene = make_scene(colour.bgr, perturbation);
  const cv::Mat1b mask = segment_garment(scene.frame, SegmentationOptions{}, scene.exclude);
  ASSERT_EQ(mask.size(), scene.frame.size());
  EXPECT_GT(iou(mask, scene.truth), 0.95);
  // Nothing of the gripper, the arm or the stray grey block survives.
  cv::Mat1b excluded = cv::Mat1b::zeros(mask.size());
  paint_regions(excluded, scene.exclude, 255);
  EXPECT_EQ(cv::countNonZero(mask & excluded), 0);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(550, 410, 50, 40))), 0);
}

INSTANTIATE_TEST_SUITE_P(
    ColoursAndConditions, SegmentationOfSyntheticFrames,
    ::testing::Combine(::testing::Values(Colour{"white", cv::Scalar(225, 228, 230)},
                                         Colour{"red", cv::Scalar(40, 40, 190)},
                                         Colour{"navy", cv::Scalar(90, 45, 30)},
                                         Colour{"grey", cv::Scalar(128, 128, 128)},
                                         Colour{"yellow", cv::Scalar(40, 200, 220)}),
                       ::testing::Values(Perturbation{"clean"}, Perturbation{"noise", 12},
                                         Perturbation{"blur", 0, 9},
                                         Perturbation{"dim", 0, 0, 0.5, 0.5},
                                         Perturbation{"bright", 0, 0, 1.5, 1.5},
                                         Perturbation{"uneven", 0, 0, 0.55, 1.35},
                                         Perturbation{"all", 10, 7, 0.6, 1.3})),
    [](const auto& info) {
      return std::get<0>(info.param).name + "_" + std::get<1>(info.param).name;
    });

TEST(Segmentation, WithoutExclusionTheGripperJoinsTheGarment) {
  // The exclusion is what removes the gripper: without it the grey gripper and arm are
  // foreground touching the garment, so the mask is measurably worse.
  const Scene scene = make_scene(cv::Scalar(225, 228, 230), Perturbation{"clean"});
  const cv::Mat1b mask = segment_garment(scene.frame, SegmentationOptions{}, {});
  EXPECT_GT(cv::countNonZero(mask(cv::Rect(0, 45, 150, 30))), 1000);
  EXPECT_LT(iou(mask, scene.truth), 0.95);
}

TEST(Segmentation, LeavesTheFrameAsItWasAndGivesTheSameMaskEveryTime) {
  // A kept frame is segmented many times (each height, the replay, the fit): blurring it in place
  // made every segmentation of it differ from the one before.
  const Scene scene = make_scene(cv::Scalar(40, 60, 170), Perturbation{"noisy", 6.0});
  const cv::Mat3b original = scene.frame.clone();
  const cv::Mat1b first = segment_garment(scene.frame, SegmentationOptions{}, scene.exclude);
  EXPECT_EQ(cv::norm(scene.frame, original, cv::NORM_INF), 0);
  const cv::Mat1b second = segment_garment(scene.frame, SegmentationOptions{}, scene.exclude);
  EXPECT_EQ(cv::countNonZero(first != second), 0);
}

TEST(Segmentation, PlainBackgroundGivesAnEmptyMask) {
  const cv::Mat3b green(480, 640, cv::Vec3b(kGreen[0], kGreen[1], kGreen[2]));
  const cv::Mat1b mask = segment_garment(green, SegmentationOptions{}, {});
  ASSERT_EQ(mask.size(), green.size());
  EXPECT_EQ(cv::countNonZero(mask), 0);
  EXPECT_TRUE(segment_garment(cv::Mat3b(), SegmentationOptions{}, {}).empty());
}

TEST(LargestComponent, KeepsOnlyTheBiggestBlob) {
  cv::Mat1b mask = cv::Mat1b::zeros(100, 100);
  cv::rectangle(mask, cv::Rect(10, 10, 30, 30), cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(60, 60, 20, 20), cv::Scalar(255), cv::FILLED);
  const cv::Mat1b kept = largest_component(mask);
  EXPECT_EQ(cv::countNonZero(kept), 900);
  EXPECT_EQ(kept(20, 20), 255);
  EXPECT_EQ(kept(70, 70), 0);
}

TEST(ProjectBall, CoversTheBallsImage) {
  PinholeCamera camera;  // identity pose: the camera frame is the world frame
  const Eigen::Vector3d centre(0.3, -0.2, 0.8);  // well off the optical axis
  const auto circle = project_ball(camera, centre, 0.04, 0);
  ASSERT_TRUE(circle);
  // Every surface point of the ball projects within the circle.
  for (int i = 0; i < 64; ++i) {
    for (int j = 0; j < 32; ++j) {
      const double theta = 2 * M_PI * i / 64, phi = M_PI * j / 31;
      const Eigen::Vector3d surface =
          centre + 0.04 * Eigen::Vector3d(std::sin(phi) * std::cos(theta),
                                          std::sin(phi) * std::sin(theta), std::cos(phi));
      EXPECT_LE((*camera.project(surface) - circle->centre_px).norm(), circle->radius_px + 1e-9);
    }
  }
  EXPECT_FALSE(project_ball(camera, Eigen::Vector3d(0, 0, -1), 0.04));
}

TEST(ProjectBall, ABallBesideTheCameraIsNotInTheImageAndOneAtTheLensCoversIt) {
  PinholeCamera camera;  // 640×480, fx = fy = 340: the image's corners lie 49.7° off the axis
  // 80° off the axis, just in front of the lens plane: out of view.
  const Eigen::Vector3d beside(0.4 * std::sin(80 * M_PI / 180), 0, 0.4 * std::cos(80 * M_PI / 180));
  EXPECT_FALSE(project_ball(camera, beside, 0.035));
  // Reaching the lens: everything is behind it.
  const auto at_lens = project_ball(camera, Eigen::Vector3d(0, 0, 0.03), 0.035);
  ASSERT_TRUE(at_lens);
  cv::Mat1b mask(480, 640, uchar(0));
  const std::vector<MaskRegion> regions{*at_lens,
                                        CapsuleRegion{{0, 0}, {10, 10}, at_lens->radius_px}};
  paint_regions(mask, regions, 255);
  EXPECT_EQ(cv::countNonZero(mask), 640 * 480);
}

}  // namespace
}  // namespace unfurl::vision
