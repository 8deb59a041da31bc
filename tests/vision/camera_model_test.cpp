#include "unfurl/vision/camera_model.hpp"

#include <gtest/gtest.h>

#include <random>

#include "test_camera.hpp"
#include "unfurl/vision/measure.hpp"

namespace unfurl::vision {
namespace {

using testing::head_calibration;

TEST(PinholeCamera, ProjectThenRayReturnsThePoint) {
  const PinholeCamera& camera = head_calibration().stereo.left;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> x(0.3, 1.2), y(-0.5, 0.5), z(0.6, 1.6);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d point(x(rng), y(rng), z(rng));
    const auto pixel = camera.project(point);
    ASSERT_TRUE(pixel);
    const Ray ray = camera.ray(*pixel);
    EXPECT_NEAR(ray.direction.norm(), 1, 1e-12);
    EXPECT_NEAR((ray.origin - camera.centre_m()).norm(), 0, 1e-12);
    // The point lies on its ray, in front of the camera.
    const Eigen::Vector3d offset = point - ray.origin;
    EXPECT_GT(offset.dot(ray.direction), 0);
    EXPECT_LT((offset - offset.dot(ray.direction) * ray.direction).norm(), 1e-9);
  }
}

TEST(PinholeCamera, RayThenProjectReturnsThePixel) {
  const PinholeCamera& camera = head_calibration().stereo.right;
  for (const Eigen::Vector2d& pixel :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(639, 479), Eigen::Vector2d(319.5, 239.5),
        Eigen::Vector2d(12.25, 400)}) {
    const Ray ray = camera.ray(pixel);
    for (double distance : {0.1, 1.0, 7.0}) {
      const auto back = camera.project(ray.origin + distance * ray.direction);
      ASSERT_TRUE(back);
      EXPECT_NEAR((*back - pixel).norm(), 0, 1e-9);
    }
  }
}

TEST(PinholeCamera, PrincipalPointIsTheOpticalAxis) {
  const PinholeCamera& camera = head_calibration().stereo.left;
  const Ray axis = camera.ray(Eigen::Vector2d(camera.cx, camera.cy));
  EXPECT_NEAR((axis.direction - camera.world_from_camera.linear().col(2)).norm(), 0, 1e-12);
  // One metre along the axis and 0.1 m to the camera's right is fx / 10 pixels right.
  const auto pixel = camera.project(camera.centre_m() + axis.direction +
                                    0.1 * camera.world_from_camera.linear().col(0));
  ASSERT_TRUE(pixel);
  EXPECT_NEAR(pixel->x(), camera.cx + camera.fx * 0.1, 1e-9);
  EXPECT_NEAR(pixel->y(), camera.cy, 1e-9);
}

TEST(PinholeCamera, PointsBehindTheCameraDoNotProject) {
  const PinholeCamera& camera = head_calibration().stereo.left;
  EXPECT_FALSE(camera.project(camera.centre_m() - camera.world_from_camera.linear().col(2)));
  EXPECT_FALSE(camera.project(camera.centre_m()));
  // Off to the side but in front: projects, outside the image.
  const auto side = camera.project(camera.centre_m() + camera.world_from_camera.linear().col(2) +
                                   5 * camera.world_from_camera.linear().col(0));
  ASSERT_TRUE(side);
  EXPECT_FALSE(camera.in_image(*side));
}

TEST(PinholeCamera, ProjectionMatrixAgreesWithProject) {
  const PinholeCamera& camera = head_calibration().stereo.right;
  const Eigen::Vector3d point(0.7, 0.1, 1.1);
  const Eigen::Vector3d h = camera.projection_matrix() * point.homogeneous();
  EXPECT_NEAR((h.hnormalized() - *camera.project(point)).norm(), 0, 1e-9);
}

TEST(TablePoint, RoundTripThroughTheImage) {
  const CameraCalibration& calibration = head_calibration();
  const PinholeCamera& camera = calibration.stereo.left;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(0.45, 1.2), y(-0.4, 0.4);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d on_table(x(rng), y(rng), 0.72);
    const auto pixel = camera.project(on_table);
    ASSERT_TRUE(pixel);
    auto back = table_point(camera, *pixel, calibration.table);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_LT((*back - on_table).norm(), 1e-9);
  }
}

TEST(TablePoint, PixelAboveTheHorizonIsAnError) {
  const CameraCalibration& calibration = head_calibration();
  const PinholeCamera& camera = calibration.stereo.left;
  // The top row looks above the horizon (the head is pitched 30° down, the half field 35°).
  auto point = table_point(camera, Eigen::Vector2d(320, 0), calibration.table);
  ASSERT_FALSE(point);
  EXPECT_NE(point.error().message.find("does not meet the table"), std::string::npos);
}

TEST(Intersect, ParallelAndBackwardRaysMissThePlane) {
  const Plane table{Eigen::Vector3d(0, 0, 0.72), Eigen::Vector3d::UnitZ()};
  EXPECT_FALSE(intersect(Ray{Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitX()}, table));
  EXPECT_FALSE(intersect(Ray{Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::UnitZ()}, table));
  const auto hit = intersect(Ray{Eigen::Vector3d(0, 0, 1), -Eigen::Vector3d::UnitZ()}, table);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->z(), 0.72, 1e-15);
}

}  // namespace
}  // namespace unfurl::vision
