#include "unfurl/vision/silhouette.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "test_camera.hpp"
#include "unfurl/vision/measure.hpp"

namespace unfurl::vision {
namespace {

using testing::head_calibration;

struct Grid {
  Eigen::Matrix3Xd positions_m;
  std::vector<std::array<int, 3>> triangles;
};

// A rectangle origin + s·u + t·v, s, t ∈ [0, 1], as an n × n grid of quads split in two.
Grid rectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
               int n) {
  Grid grid;
  grid.positions_m.resize(3, (n + 1) * (n + 1));
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      grid.positions_m.col(i * (n + 1) + j) = origin + u * (double(i) / n) + v * (double(j) / n);
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int a = i * (n + 1) + j, b = a + 1, c = a + n + 1, d = c + 1;
      grid.triangles.push_back({a, c, d});
      grid.triangles.push_back({a, d, b});
    }
  }
  return grid;
}

double iou(const cv::Mat1b& a, const cv::Mat1b& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / cv::countNonZero(a | b);
}

// Distance from p to the boundary of the convex polygon `corners`.
double distance_to_boundary(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& corners) {
  double best = INFINITY;
  for (size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector2d a = corners[i], ab = corners[(i + 1) % corners.size()] - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

TEST(Silhouette, FlatRectangleFacingTheCameraMatchesItsProjection) {
  const PinholeCamera& camera = head_calibration().stereo.left;
  // 0.4 × 0.5 m, parallel to the image plane, 0.8 m along the optical axis.
  const Eigen::Matrix3d axes = camera.world_from_camera.linear();
  const Eigen::Vector3d centre = camera.centre_m() + 0.8 * axes.col(2);
  const Eigen::Vector3d u = 0.4 * axes.col(0), v = 0.5 * axes.col(1);
  const Grid grid = rectangle(centre - u / 2 - v / 2, u, v, 12);
  const cv::Mat1b mask = render_silhouette(camera, grid.positions_m, grid.triangles);
  ASSERT_EQ(mask.cols, 640);
  ASSERT_EQ(mask.rows, 480);
  // Analytically: a 170 × 212.5 px rectangle centred on the principal point.
  const double half_w = camera.fx * 0.2 / 0.8, half_h = camera.fy * 0.25 / 0.8;
  int wrong = 0;
  for (int row = 0; row < mask.rows; ++row) {
    for (int col = 0; col < mask.cols; ++col) {
      const double dx = std::abs(col - camera.cx), dy = std::abs(row - camera.cy);
      const bool inside = dx < half_w && dy < half_h;
      const bool clear = std::abs(dx - half_w) > 1 && std::abs(dy - half_h) > 1;  // not at the edge
      if (clear && inside != (mask(row, col) != 0)) ++wrong;
    }
  }
  EXPECT_EQ(wrong, 0);  // no seams between the 288 triangles, nothing outside
  ContourOptions options;
  options.start_px = Eigen::Vector2d(camera.cx - half_w, camera.cy - half_h);
  options.end_px = Eigen::Vector2d(camera.cx + half_w, camera.cy - half_h);
  auto contour = extract_contour(mask, options);
  ASSERT_TRUE(contour) << contour.error().message;
  const std::vector<Eigen::Vector2d> corners = {{camera.cx - half_w, camera.cy - half_h},
                                                {camera.cx - half_w, camera.cy + half_h},
                                                {camera.cx + half_w, camera.cy + half_h},
                                                {camera.cx + half_w, camera.cy - half_h}};
  for (const auto& point : *contour) EXPECT_LT(distance_to_boundary(point, corners), 1.0);
}

TEST(Silhouette, HangingRectangleProjectsToTheQuadOfItsCorners) {
  // A vertical rectangle in the plane x = 0.6 (not parallel to the pitched image plane): its
  // image is the quadrilateral of its projected corners.
  const PinholeCamera& camera = head_calibration().stereo.right;
  const Grid grid = rectangle(Eigen::Vector3d(0.6, 0.2, 1.4), Eigen::Vector3d(0, -0.4, 0),
                              Eigen::Vector3d(0, 0, -0.55), 10);
  const cv::Mat1b mask = render_silhouette(camera, grid.positions_m, grid.triangles);
  std::vector<cv::Point> quad;
  for (const Eigen::Vector3d& corner :
       {Eigen::Vector3d(0.6, 0.2, 1.4), Eigen::Vector3d(0.6, 0.2, 0.85),
        Eigen::Vector3d(0.6, -0.2, 0.85), Eigen::Vector3d(0.6, -0.2, 1.4)}) {
    const Eigen::Vector2d p = *camera.project(corner);
    quad.emplace_back(static_cast<int>(std::lround(p.x() * 256)),
                      static_cast<int>(std::lround(p.y() * 256)));
  }
  cv::Mat1b analytic = cv::Mat1b::zeros(mask.size());
  cv::fillConvexPoly(analytic, quad, cv::Scalar(255), cv::LINE_8, 8);
  EXPECT_GT(iou(mask, analytic), 0.99);
}

// The left camera's pixels whose ray meets the table plane within x ∈ (x_min, x_max),
// |y| < half_y_m: the exact silhouette of that rectangle.
cv::Mat1b table_rectangle_pixels(const CameraCalibration& calibration, double x_min_m,
                                 double x_max_m, double half_y_m) {
  const PinholeCamera& camera = calibration.stereo.left;
  cv::Mat1b truth = cv::Mat1b::zeros(camera.height, camera.width);
  for (int row = 0; row < truth.rows; ++row) {
    for (int col = 0; col < truth.cols; ++col) {
      const auto point = intersect(camera.ray(Eigen::Vector2d(col, row)), calibration.table);
      if (point && point->x() > x_min_m && point->x() < x_max_m && std::abs(point->y()) < half_y_m)
        truth(row, col) = 255;
    }
  }
  return truth;
}

TEST(Silhouette, TrianglesReachingBehindTheCameraAreClipped) {
  // The table plane from x = −2 m (behind the head) to 1.2 m, as two big triangles. Every pixel
  // whose ray meets that rectangle is covered, and no other.
  const CameraCalibration& calibration = head_calibration();
  const PinholeCamera& camera = calibration.stereo.left;
  const Grid grid = rectangle(Eigen::Vector3d(-2, -0.4, 0.72), Eigen::Vector3d(3.2, 0, 0),
                              Eigen::Vector3d(0, 0.8, 0), 1);
  const cv::Mat1b mask = render_silhouette(camera, grid.positions_m, grid.triangles);
  const cv::Mat1b truth = table_rectangle_pixels(calibration, -2, 1.2, 0.4);
  ASSERT_GT(cv::countNonZero(truth), 10000);
  EXPECT_GT(iou(mask, truth), 0.99);
}

TEST(Silhouette, TrianglesInFrontButFarBeyondTheFrameAreClippedToIt) {
  // The table plane 0.3–30 m out and 40 m wide, in front of the camera but projecting far past
  // the image's guard band on three sides: covered exactly where the rays meet it.
  const CameraCalibration& calibration = head_calibration();
  const PinholeCamera& camera = calibration.stereo.left;
  const Grid grid = rectangle(Eigen::Vector3d(0.3, -20, 0.72), Eigen::Vector3d(29.7, 0, 0),
                              Eigen::Vector3d(0, 40, 0), 1);
  const cv::Mat1b mask = render_silhouette(camera, grid.positions_m, grid.triangles);
  const cv::Mat1b truth = table_rectangle_pixels(calibration, 0.3, 30, 20);
  ASSERT_GT(cv::countNonZero(truth), 10000);
  EXPECT_GT(iou(mask, truth), 0.99);
}

TEST(Silhouette, NonFiniteVertexDrawsNothing) {
  const PinholeCamera& camera = head_calibration().stereo.left;
  Grid grid = rectangle(Eigen::Vector3d(0.6, 0.2, 1.4), Eigen::Vector3d(0, -0.4, 0),
                        Eigen::Vector3d(0, 0, -0.5), 1);
  const int full = cv::countNonZero(render_silhouette(camera, grid.positions_m, grid.triangles));
  grid.positions_m(0, 1) = std::nan("");  // a vertex of the second triangle only
  const int half = cv::countNonZero(render_silhouette(camera, grid.positions_m, grid.triangles));
  EXPECT_GT(half, full / 3);
  EXPECT_LT(half, 2 * full / 3);
}

TEST(Silhouette, WhollyBehindTheCameraIsEmpty) {
  const PinholeCamera& camera = head_calibration().stereo.left;
  const Grid grid = rectangle(Eigen::Vector3d(-1, -0.4, 1.2), Eigen::Vector3d(0, 0.8, 0),
                              Eigen::Vector3d(0, 0, 0.5), 2);
  EXPECT_EQ(cv::countNonZero(render_silhouette(camera, grid.positions_m, grid.triangles)), 0);
}

// The horizontal unit vector in the vertical plane through `gripper` that faces the camera.
Eigen::Vector3d across_facing_plane(const PinholeCamera& camera, const Eigen::Vector3d& gripper) {
  Eigen::Vector3d towards_camera = camera.centre_m() - gripper;
  towards_camera.z() = 0;
  return Eigen::Vector3d::UnitZ().cross(towards_camera).normalized();
}

TEST(HangingHeight, RenderedRectangleMeasuresItsLength) {
  const PinholeCamera& camera = head_calibration().stereo.left;
  for (const double length_m : {0.3, 0.55, 0.7}) {
    for (const double gripper_y : {0.0, 0.15, -0.25}) {
      // Held at the middle of its top edge, hanging in the vertical plane through the gripper
      // that faces the camera (the measurement's model).
      const Eigen::Vector3d gripper(0.6, gripper_y, 1.4);
      const Eigen::Vector3d across = 0.3 * across_facing_plane(camera, gripper);
      const Grid grid =
          rectangle(gripper - across / 2, across, Eigen::Vector3d(0, 0, -length_m), 8);
      const cv::Mat1b mask = render_silhouette(camera, grid.positions_m, grid.triangles);
      auto height = measure_hanging_height(camera, mask, gripper);
      ASSERT_TRUE(height) << height.error().message;
      EXPECT_NEAR(height->height_m, length_m, 0.01) << "y = " << gripper_y;
      EXPECT_NEAR(height->lowest_point_m.z(), 1.4 - length_m, 0.01);
    }
  }
}

TEST(HangingHeight, OffThePlaneTheErrorStaysWithinItsBound) {
  // Turned by ψ out of the facing plane, a bottom-edge point at lateral offset w sits w·sin ψ
  // nearer the camera or farther away, and back-projected onto the facing plane it lands
  // w·sin ψ·tan(elevation) too low. The measurement overestimates by at most that much.
  const PinholeCamera& camera = head_calibration().stereo.left;
  const Eigen::Vector3d gripper(0.6, -0.25, 1.4);
  const double length_m = 0.55, half_width_m = 0.15;
  const Eigen::Vector3d facing = across_facing_plane(camera, gripper);
  for (const double turn_deg : {5.0, 20.0}) {
    const Eigen::Vector3d across =
        2 * half_width_m *
        (Eigen::AngleAxisd(turn_deg * M_PI / 180, Eigen::Vector3d::UnitZ()) * facing);
    const Grid grid = rectangle(gripper - across / 2, across, Eigen::Vector3d(0, 0, -length_m), 8);
    auto height = measure_hanging_height(
        camera, render_silhouette(camera, grid.positions_m, grid.triangles), gripper);
    ASSERT_TRUE(height);
    const Eigen::Vector3d bottom = gripper - Eigen::Vector3d(0, 0, length_m);
    const Eigen::Vector3d to_bottom = bottom - camera.centre_m();
    const double tan_elevation = -to_bottom.z() / to_bottom.head<2>().norm();
    const double bound = half_width_m * std::sin(turn_deg * M_PI / 180) * tan_elevation * 1.1;
    EXPECT_GE(height->height_m, length_m - 0.005) << turn_deg;
    EXPECT_LE(height->height_m, length_m + bound + 0.005) << turn_deg;
  }
}

TEST(HangingHeight, NarrowStripLikeTheOneGraspOptimum) {
  // §V: the one-grasp optimum is a vertical line below the gripper. A 1 cm wide strip of it.
  const PinholeCamera& camera = head_calibration().stereo.left;
  const Eigen::Vector3d gripper(0.65, 0.1, 1.45);
  const Grid grid = rectangle(gripper + Eigen::Vector3d(0, 0.005, 0), Eigen::Vector3d(0, -0.01, 0),
                              Eigen::Vector3d(0, 0, -0.62), 20);
  auto height = measure_hanging_height(
      camera, render_silhouette(camera, grid.positions_m, grid.triangles), gripper);
  ASSERT_TRUE(height) << height.error().message;
  EXPECT_NEAR(height->height_m, 0.62, 0.01);
}

TEST(HangingHeight, EmptyMaskAndGarmentAboveTheGripperAreErrors) {
  const PinholeCamera& camera = head_calibration().stereo.left;
  EXPECT_FALSE(
      measure_hanging_height(camera, cv::Mat1b::zeros(480, 640), Eigen::Vector3d(0.6, 0, 1.4)));
  const Grid grid = rectangle(Eigen::Vector3d(0.6, 0.15, 1.4), Eigen::Vector3d(0, -0.3, 0),
                              Eigen::Vector3d(0, 0, 0.1), 2);
  auto above =
      measure_hanging_height(camera, render_silhouette(camera, grid.positions_m, grid.triangles),
                             Eigen::Vector3d(0.6, 0, 1.2));
  ASSERT_FALSE(above);
  EXPECT_NE(above.error().message.find("not below the gripper"), std::string::npos);
}

TEST(HangingHeight, GarmentCutOffByTheFrameIsRefused) {
  // 1.45 m long from z = 1.45, down to the floor: 67° below the camera, out of the bottom of the
  // image (the lower edge of the view is 65° down).
  const PinholeCamera& camera = head_calibration().stereo.left;
  const Eigen::Vector3d gripper(0.6, 0, 1.45);
  const Grid grid = rectangle(gripper + Eigen::Vector3d(0, 0.15, 0), Eigen::Vector3d(0, -0.3, 0),
                              Eigen::Vector3d(0, 0, -1.45), 4);
  auto height = measure_hanging_height(
      camera, render_silhouette(camera, grid.positions_m, grid.triangles), gripper);
  ASSERT_FALSE(height);
  EXPECT_NE(height.error().message.find("out of view"), std::string::npos);
}

TEST(Silhouette, ExclusionRegionsAreClearedAsInSegmentation) {
  const PinholeCamera& camera = head_calibration().stereo.left;
  const Eigen::Vector3d left_gripper(0.6, 0.2, 1.4), right_gripper(0.6, -0.2, 1.4);
  const Grid grid =
      rectangle(left_gripper, right_gripper - left_gripper, Eigen::Vector3d(0, 0, -0.5), 6);
  const std::vector<MaskRegion> exclude = {*project_ball(camera, left_gripper, 0.04),
                                           *project_ball(camera, right_gripper, 0.04)};
  const cv::Mat1b plain = render_silhouette(camera, grid.positions_m, grid.triangles);
  const cv::Mat1b cleared = render_silhouette(camera, grid.positions_m, grid.triangles, exclude);
  cv::Mat1b regions = cv::Mat1b::zeros(plain.size());
  paint_regions(regions, exclude, 255);
  EXPECT_GT(cv::countNonZero(plain & regions), 500);
  EXPECT_EQ(cv::countNonZero(cleared & regions), 0);
  EXPECT_EQ(cv::countNonZero(cleared), cv::countNonZero(plain) - cv::countNonZero(plain & regions));
  // predict_contour (bounding box) clears the same pixels as the full frame.
  ContourOptions options;
  options.start_px = *camera.project(left_gripper);
  options.end_px = *camera.project(right_gripper);
  auto predicted = predict_contour(camera, grid.positions_m, grid.triangles, options, exclude);
  auto direct = extract_contour(cleared, options);
  ASSERT_TRUE(predicted);
  ASSERT_TRUE(direct);
  for (size_t i = 0; i < direct->size(); ++i) {
    EXPECT_LT(((*predicted)[i] - (*direct)[i]).norm(), 1e-9) << i;
  }
  // The contour goes round the gripper's notch: no sample inside the excluded circle.
  const auto& circle = std::get<CircleRegion>(exclude[0]);
  for (const auto& point : *predicted) {
    EXPECT_GT((point - circle.centre_px).norm(), circle.radius_px - 1.5);
  }
}

TEST(PredictContour, IsExtractContourOfTheSilhouette) {
  const PinholeCamera& camera = head_calibration().stereo.left;
  const Grid grid = rectangle(Eigen::Vector3d(0.6, 0.2, 1.4), Eigen::Vector3d(0, -0.4, 0),
                              Eigen::Vector3d(0, 0, -0.5), 6);
  ContourOptions options;
  options.start_px = *camera.project(Eigen::Vector3d(0.6, 0.2, 1.4));
  options.end_px = *camera.project(Eigen::Vector3d(0.6, -0.2, 1.4));
  auto predicted = predict_contour(camera, grid.positions_m, grid.triangles, options);
  auto direct =
      extract_contour(render_silhouette(camera, grid.positions_m, grid.triangles), options);
  ASSERT_TRUE(predicted);
  ASSERT_TRUE(direct);
  ASSERT_EQ(predicted->size(), direct->size());
  for (size_t i = 0; i < direct->size(); ++i) {
    EXPECT_LT(((*predicted)[i] - (*direct)[i]).norm(), 1e-9) << i;
  }
  // It opens at the left gripper (the robot's left, image left) and ends at the right one.
  // (Within the gripper zone, 3 px, and the rasterisation's half pixel.)
  EXPECT_LT((predicted->front() - options.start_px).norm(), 4.0);
  EXPECT_LT((predicted->back() - *options.end_px).norm(), 4.0);
  EXPECT_LT(predicted->front().x(), predicted->back().x());
}

}  // namespace
}  // namespace unfurl::vision
