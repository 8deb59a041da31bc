#include "unfurl/vision/mask_region.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace unfurl::vision {

namespace {

// cv drawing takes fixed-point coordinates with this many fractional bits.
constexpr int kShift = 4;
constexpr double kScale = 1 << kShift;
// Keeps far-off coordinates inside cv's int range (they are clipped to the image anyway).
constexpr double kLimitPx = 1e6;

cv::Point fixed(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(std::clamp(p.x(), -kLimitPx, kLimitPx) * kScale)),
          static_cast<int>(std::lround(std::clamp(p.y(), -kLimitPx, kLimitPx) * kScale))};
}

int fixed_length(double px) {
  return static_cast<int>(std::lround(std::clamp(px, 0.0, kLimitPx) * kScale));
}

struct Painter {
  cv::Mat1b& mask;
  uchar value;
  Eigen::Vector2d origin_px;

  cv::Point at(const Eigen::Vector2d& p) const { return fixed(p - origin_px); }

  // A region this large covers any image; OpenCV refuses thick lines past 32767 px.
  static constexpr double kCoversAnyImagePx = 16000;

  void operator()(const CircleRegion& circle) const {
    if (!(circle.radius_px > 0)) return;
    if (circle.radius_px >= kCoversAnyImagePx) {
      mask.setTo(cv::Scalar(value));
      return;
    }
    cv::circle(mask, at(circle.centre_px), fixed_length(circle.radius_px), cv::Scalar(value),
               cv::FILLED, cv::LINE_8, kShift);
  }
  void operator()(const CapsuleRegion& capsule) const {
    if (!(capsule.radius_px > 0)) return;
    if (capsule.radius_px >= kCoversAnyImagePx) {
      mask.setTo(cv::Scalar(value));
      return;
    }
    // A thick line has round caps in OpenCV: exactly a capsule. Its thickness is an integer.
    const int thickness = std::max(1, static_cast<int>(std::ceil(2 * capsule.radius_px)));
    cv::line(mask, at(capsule.a_px), at(capsule.b_px), cv::Scalar(value), thickness, cv::LINE_8,
             kShift);
    (*this)(CircleRegion{capsule.a_px, capsule.radius_px});
    (*this)(CircleRegion{capsule.b_px, capsule.radius_px});
  }
  void operator()(const PolygonRegion& polygon) const {
    if (polygon.corners_px.size() < 3) return;
    std::vector<cv::Point> corners;
    for (const auto& corner : polygon.corners_px) corners.push_back(at(corner));
    const std::vector<std::vector<cv::Point>> polygons{corners};
    cv::fillPoly(mask, polygons, cv::Scalar(value), cv::LINE_8, kShift);
  }
};

}  // namespace

void paint_regions(cv::Mat1b& mask, std::span<const MaskRegion> regions, uchar value,
                   const Eigen::Vector2d& origin_px) {
  for (const auto& region : regions) std::visit(Painter{mask, value, origin_px}, region);
}

std::optional<CircleRegion> project_ball(const PinholeCamera& camera,
                                         const Eigen::Vector3d& centre_m, double radius_m,
                                         double margin_px) {
  const Eigen::Vector3d in_camera = camera.world_from_camera.inverse(Eigen::Isometry) * centre_m;
  const auto centre = camera.project_camera(in_camera);
  if (!centre) return std::nullopt;
  const double distance = in_camera.norm();
  // Inside the ball, or a ball reaching past 90° off the axis: it covers everything.
  constexpr double kEverywherePx = 1e6;
  if (distance <= radius_m) return CircleRegion{*centre, kEverywherePx};
  const double angular_radius = std::asin(radius_m / distance);
  const double off_axis = std::acos(std::clamp(in_camera.z() / distance, -1.0, 1.0));
  // Entirely outside the cone through the image's corners: not in the image at all (a gripper
  // parked beside the head, nearly 90° off the axis).
  const double corner_angle =
      std::atan(std::hypot((camera.width / 2.0) / camera.fx, (camera.height / 2.0) / camera.fy));
  if (off_axis - angular_radius > corner_angle) return std::nullopt;
  if (off_axis + angular_radius >= M_PI / 2 - 1e-6) return CircleRegion{*centre, kEverywherePx};
  // Off the axis the ball images as an ellipse stretched away from the principal point; its far
  // end, at tan(off_axis + angular_radius), is the farthest point from the projected centre.
  const double reach_px =
      std::max(camera.fx, camera.fy) * (std::tan(off_axis + angular_radius) - std::tan(off_axis));
  return CircleRegion{*centre, reach_px + margin_px};
}

std::optional<CapsuleRegion> project_capsule(const PinholeCamera& camera,
                                             const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                                             double radius_m, double margin_px) {
  const auto a = project_ball(camera, a_m, radius_m, margin_px);
  const auto b = project_ball(camera, b_m, radius_m, margin_px);
  if (!a || !b) return std::nullopt;
  return CapsuleRegion{a->centre_px, b->centre_px, std::max(a->radius_px, b->radius_px)};
}

}  // namespace unfurl::vision
