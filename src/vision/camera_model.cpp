#include "unfurl/vision/camera_model.hpp"

#include <cmath>

namespace unfurl::vision {

std::optional<Eigen::Vector3d> intersect(const Ray& ray, const Plane& plane) {
  const double along = plane.normal.dot(ray.direction);
  // Grazing rays meet the plane so far away (or so ill-conditioned) that the point is useless.
  if (std::abs(along) < 1e-9) return std::nullopt;
  const double distance = plane.normal.dot(plane.point_m - ray.origin) / along;
  if (!(distance > 0)) return std::nullopt;
  return ray.origin + distance * ray.direction;
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& world_m) const {
  return project_camera(world_from_camera.inverse(Eigen::Isometry) * world_m);
}

std::optional<Eigen::Vector2d> PinholeCamera::project_camera(
    const Eigen::Vector3d& camera_m) const {
  if (!(camera_m.z() > kMinDepthM)) return std::nullopt;
  return Eigen::Vector2d(cx + fx * camera_m.x() / camera_m.z(),
                         cy + fy * camera_m.y() / camera_m.z());
}

Ray PinholeCamera::ray(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d camera_direction((pixel.x() - cx) / fx, (pixel.y() - cy) / fy, 1.0);
  return Ray{world_from_camera.translation(),
             (world_from_camera.linear() * camera_direction).normalized()};
}

bool PinholeCamera::in_image(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < width - 0.5 &&
         pixel.y() < height - 0.5;
}

Eigen::Matrix<double, 3, 4> PinholeCamera::projection_matrix() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse(Eigen::Isometry);
  Eigen::Matrix<double, 3, 4> p;
  p.leftCols<3>() = k * camera_from_world.linear();
  p.col(3) = k * camera_from_world.translation();
  return p;
}

}  // namespace unfurl::vision
