#include "unfurl/world/camera_render.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>

namespace unfurl::world {
namespace {

const cv::Scalar kBackdropBgr(60, 160, 50);
const cv::Scalar kTableBgr(70, 175, 60);
const cv::Scalar kGripperBgr(45, 45, 45);

// Fills a convex 3D polygon if every corner is in front of the camera (near-plane clipping is
// not needed for this scene: everything drawn lies well in front of the head).
void fill_polygon(cv::Mat3b& image, const vision::PinholeCamera& camera,
                  const std::vector<Eigen::Vector3d>& corners_m, const cv::Scalar& bgr) {
  std::vector<cv::Point> pixels;
  constexpr int kShift = 4;  // sub-pixel precision for cv::fillConvexPoly
  for (const auto& corner : corners_m) {
    auto pixel = camera.project(corner);
    if (!pixel) return;
    pixels.emplace_back(static_cast<int>(std::lround(pixel->x() * (1 << kShift))),
                        static_cast<int>(std::lround(pixel->y() * (1 << kShift))));
  }
  std::vector<cv::Point> hull;
  cv::convexHull(pixels, hull);
  cv::fillConvexPoly(image, hull, bgr, cv::LINE_AA, kShift);
}

std::vector<Eigen::Vector3d> box_corners(const Eigen::Isometry3d& pose,
                                         const Eigen::Vector3d& half_m) {
  std::vector<Eigen::Vector3d> corners;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d sign((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1);
    corners.push_back(pose * half_m.cwiseProduct(sign));
  }
  return corners;
}

}  // namespace

RenderScene scene_of(const ClothWorld& world, const Eigen::Matrix3Xd& positions_m) {
  RenderScene scene;
  scene.positions_m = &positions_m;
  scene.triangles = &world.mesh().triangles;
  scene.grippers = {world.gripper_pose(kLeftGripper), world.gripper_pose(kRightGripper)};
  scene.table = world.table();
  return scene;
}

cv::Mat3b render_camera_frame(const vision::PinholeCamera& camera, const RenderScene& scene,
                              const CameraNoise& noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  cv::Mat3b image(camera.height, camera.width);
  image.setTo(kBackdropBgr);

  const TableBox& table = scene.table;
  const double top_z = table.top_z_m();
  const Eigen::Vector3d c = table.centre_m, h = table.half_size_m;
  fill_polygon(image, camera,
               {{c.x() - h.x(), c.y() - h.y(), top_z},
                {c.x() + h.x(), c.y() - h.y(), top_z},
                {c.x() + h.x(), c.y() + h.y(), top_z},
                {c.x() - h.x(), c.y() + h.y(), top_z}},
               kTableBgr);

  // Painter's algorithm over the cloth's triangles and the grippers: far to near.
  struct Item {
    double depth_m;
    int triangle;  // or −1 − gripper
  };
  const Eigen::Isometry3d camera_from_world = camera.world_from_camera.inverse();
  std::vector<Item> items;
  const Eigen::Matrix3Xd& x = *scene.positions_m;
  const auto& triangles = *scene.triangles;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    const Eigen::Vector3d centroid = (x.col(tri[0]) + x.col(tri[1]) + x.col(tri[2])) / 3.0;
    items.push_back({(camera_from_world * centroid).z(), static_cast<int>(t)});
  }
  for (int g = 0; g < 2; ++g) {
    items.push_back({(camera_from_world * scene.grippers[g].translation()).z(), -1 - g});
  }
  std::sort(items.begin(), items.end(),
            [](const Item& a, const Item& b) { return a.depth_m > b.depth_m; });

  const Eigen::Vector3d light = Eigen::Vector3d(-0.4, 0.3, 1.0).normalized();
  for (const Item& item : items) {
    if (item.triangle < 0) {
      const Eigen::Isometry3d& pose = scene.grippers[-1 - item.triangle];
      // Palm and fingers as one dark box behind the tool point.
      Eigen::Isometry3d body = pose * Eigen::Translation3d(0, 0, -0.04);
      fill_polygon(image, camera, box_corners(body, {0.025, 0.012, 0.045}), kGripperBgr);
      continue;
    }
    const auto& tri = triangles[item.triangle];
    const Eigen::Vector3d a = x.col(tri[0]), b = x.col(tri[1]), cc = x.col(tri[2]);
    Eigen::Vector3d normal = (b - a).cross(cc - a);
    if (normal.norm() < 1e-12) continue;
    normal.normalize();
    // Two-sided cloth: light whichever side faces the camera.
    if (normal.dot(camera.centre_m() - a) < 0) normal = -normal;
    const double shade = 0.45 + 0.55 * std::abs(normal.dot(light));
    fill_polygon(image, camera, {a, b, cc}, scene.cloth_bgr * shade);
  }

  std::uniform_real_distribution<double> gain(1.0 - noise.lighting_variation,
                                              1.0 + noise.lighting_variation);
  cv::Mat image_f;
  image.convertTo(image_f, CV_32FC3, gain(rng));
  if (noise.blur_sigma_px > 0)
    cv::GaussianBlur(image_f, image_f, cv::Size(0, 0), noise.blur_sigma_px);
  cv::Mat grain(image_f.size(), CV_32FC3);
  cv::RNG grain_rng(rng());
  grain_rng.fill(grain, cv::RNG::NORMAL, 0.0, noise.pixel_noise_sd);
  image_f += grain;
  cv::Mat3b out;
  image_f.convertTo(out, CV_8UC3);
  return out;
}

}  // namespace unfurl::world
