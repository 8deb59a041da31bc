#include "unfurl/vision/silhouette.hpp"

#include <cassert>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace unfurl::vision {

namespace {

// Fixed-point bits for cv::fillConvexPoly: sub-pixel vertex positions keep the silhouette
// within a pixel of the analytic projection.
constexpr int kShift = 8;

// Sutherland–Hodgman against one half-plane/half-space: keeps the points with inside(p) ≥ 0.
template <class Point, class Inside>
void clip(std::vector<Point>& polygon, Inside inside) {
  std::vector<Point> out;
  out.reserve(polygon.size() + 2);
  for (size_t i = 0; i < polygon.size(); ++i) {
    const Point& a = polygon[i];
    const Point& b = polygon[(i + 1) % polygon.size()];
    const double da = inside(a), db = inside(b);
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  polygon = std::move(out);
}

}  // namespace

cv::Mat1b render_silhouette(const PinholeCamera& camera, const Eigen::Matrix3Xd& positions_m,
                            std::span<const std::array<int, 3>> triangles, double near_m) {
  cv::Mat1b mask = cv::Mat1b::zeros(camera.height, camera.width);
  const Eigen::Isometry3d camera_from_world = camera.world_from_camera.inverse(Eigen::Isometry);
  const Eigen::Matrix3Xd in_camera = camera_from_world * positions_m;
  // Vertices are clipped to a guard band of one image size around the image: exact for convex
  // polygons, and it keeps fixed-point coordinates far from int overflow.
  const double left = -camera.width, right = 2.0 * camera.width;
  const double top = -camera.height, bottom = 2.0 * camera.height;

  std::vector<Eigen::Vector3d> polygon;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<cv::Point> fixed;
  for (const auto& triangle : triangles) {
    polygon.clear();
    for (int index : triangle) {
      assert(index >= 0 && index < positions_m.cols());
      polygon.push_back(in_camera.col(index));
    }
    clip(polygon, [&](const Eigen::Vector3d& p) { return p.z() - near_m; });
    if (polygon.size() < 3) continue;
    pixels.clear();
    for (const auto& p : polygon) {
      pixels.emplace_back(camera.cx + camera.fx * p.x() / p.z(),
                          camera.cy + camera.fy * p.y() / p.z());
    }
    clip(pixels, [&](const Eigen::Vector2d& p) { return p.x() - left; });
    clip(pixels, [&](const Eigen::Vector2d& p) { return right - p.x(); });
    clip(pixels, [&](const Eigen::Vector2d& p) { return p.y() - top; });
    clip(pixels, [&](const Eigen::Vector2d& p) { return bottom - p.y(); });
    if (pixels.size() < 3) continue;
    fixed.clear();
    for (const auto& p : pixels) {
      fixed.emplace_back(static_cast<int>(std::lround(p.x() * (1 << kShift))),
                         static_cast<int>(std::lround(p.y() * (1 << kShift))));
    }
    cv::fillConvexPoly(mask, fixed, cv::Scalar(255), cv::LINE_8, kShift);
  }
  return mask;
}

Result<Contour> predict_contour(const PinholeCamera& camera, const Eigen::Matrix3Xd& positions_m,
                                std::span<const std::array<int, 3>> triangles,
                                const ContourOptions& options) {
  return extract_contour(render_silhouette(camera, positions_m, triangles), options);
}

}  // namespace unfurl::vision
