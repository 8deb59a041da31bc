#include "unfurl/vision/silhouette.hpp"

#include <algorithm>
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

namespace {

// Rasterises into `mask`, which holds the image region `region` (pixel (0, 0) of the mask is
// image pixel region.tl()).
void rasterise(const PinholeCamera& camera, const Eigen::Matrix3Xd& in_camera,
               std::span<const std::array<int, 3>> triangles, double near_m, const cv::Rect& region,
               cv::Mat1b& mask) {
  // Polygons are clipped to a guard band of one image size around the region: exact for convex
  // polygons, and it keeps fixed-point coordinates far from int overflow.
  const double left = region.x - camera.width, right = region.x + region.width + camera.width;
  const double top = region.y - camera.height, bottom = region.y + region.height + camera.height;
  const Eigen::Vector2d origin(region.x, region.y);

  std::vector<Eigen::Vector3d> polygon;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<cv::Point> fixed;
  for (const auto& triangle : triangles) {
    polygon.clear();
    for (int index : triangle) {
      assert(index >= 0 && index < in_camera.cols());
      polygon.push_back(in_camera.col(index));
    }
    // A non-finite vertex (a failed simulation) draws nothing rather than an arbitrary polygon.
    if (!(polygon[0].allFinite() && polygon[1].allFinite() && polygon[2].allFinite())) continue;
    // Clipping is for the rare triangle near the camera or far outside the image: the usual one
    // is drawn as it is (clip() allocates, and the contour update rasterises ~10⁸ triangles).
    const bool in_front =
        polygon[0].z() > near_m && polygon[1].z() > near_m && polygon[2].z() > near_m;
    if (!in_front) clip(polygon, [&](const Eigen::Vector3d& p) { return p.z() - near_m; });
    if (polygon.size() < 3) continue;
    pixels.clear();
    bool inside_band = true;
    for (const auto& p : polygon) {
      const Eigen::Vector2d& px = pixels.emplace_back(camera.cx + camera.fx * p.x() / p.z(),
                                                      camera.cy + camera.fy * p.y() / p.z());
      inside_band =
          inside_band && px.x() >= left && px.x() <= right && px.y() >= top && px.y() <= bottom;
    }
    if (!inside_band) {
      clip(pixels, [&](const Eigen::Vector2d& p) { return p.x() - left; });
      clip(pixels, [&](const Eigen::Vector2d& p) { return right - p.x(); });
      clip(pixels, [&](const Eigen::Vector2d& p) { return p.y() - top; });
      clip(pixels, [&](const Eigen::Vector2d& p) { return bottom - p.y(); });
    }
    if (pixels.size() < 3) continue;
    fixed.clear();
    for (const auto& p : pixels) {
      const Eigen::Vector2d local = p - origin;
      fixed.emplace_back(static_cast<int>(std::lround(local.x() * (1 << kShift))),
                         static_cast<int>(std::lround(local.y() * (1 << kShift))));
    }
    cv::fillConvexPoly(mask, fixed, cv::Scalar(255), cv::LINE_8, kShift);
  }
}

}  // namespace

cv::Mat1b render_silhouette(const PinholeCamera& camera, const Eigen::Matrix3Xd& positions_m,
                            std::span<const std::array<int, 3>> triangles,
                            std::span<const MaskRegion> exclude, double near_m) {
  cv::Mat1b mask = cv::Mat1b::zeros(camera.height, camera.width);
  const Eigen::Matrix3Xd in_camera =
      camera.world_from_camera.inverse(Eigen::Isometry) * positions_m;
  rasterise(camera, in_camera, triangles, near_m, cv::Rect(0, 0, camera.width, camera.height),
            mask);
  paint_regions(mask, exclude, 0);
  return mask;
}

Result<Contour> predict_contour(const PinholeCamera& camera, const Eigen::Matrix3Xd& positions_m,
                                std::span<const std::array<int, 3>> triangles,
                                const ContourOptions& options,
                                std::span<const MaskRegion> exclude) {
  const Eigen::Matrix3Xd in_camera =
      camera.world_from_camera.inverse(Eigen::Isometry) * positions_m;
  const cv::Rect image(0, 0, camera.width, camera.height);
  // The mesh usually covers a fraction of the frame: rasterise and trace only its bounding box
  // (with a margin, so that the contour never runs along a cut edge and comes out exactly as
  // from the full frame). A vertex too near or behind the camera can project anywhere: then
  // the whole frame.
  cv::Rect region = image;
  if (in_camera.cols() > 0 && in_camera.row(2).minCoeff() > kSilhouetteNearM) {
    const Eigen::ArrayXd u =
        camera.cx + camera.fx * in_camera.row(0).array() / in_camera.row(2).array();
    const Eigen::ArrayXd v =
        camera.cy + camera.fy * in_camera.row(1).array() / in_camera.row(2).array();
    constexpr double kMarginPx = 3;
    const double x0 = std::max(0.0, std::floor(u.minCoeff() - kMarginPx));
    const double y0 = std::max(0.0, std::floor(v.minCoeff() - kMarginPx));
    const double x1 = std::min<double>(camera.width, std::ceil(u.maxCoeff() + kMarginPx));
    const double y1 = std::min<double>(camera.height, std::ceil(v.maxCoeff() + kMarginPx));
    if (x1 <= x0 || y1 <= y0)
      return extract_contour(cv::Mat1b::zeros(camera.height, camera.width), options);
    region = cv::Rect(static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1 - x0),
                      static_cast<int>(y1 - y0));
  }
  cv::Mat1b mask = cv::Mat1b::zeros(region.height, region.width);
  rasterise(camera, in_camera, triangles, kSilhouetteNearM, region, mask);
  const Eigen::Vector2d origin(region.x, region.y);
  paint_regions(mask, exclude, 0, origin);
  ContourOptions local = options;
  local.start_px -= origin;
  if (local.end_px) *local.end_px -= origin;
  auto contour = extract_contour(mask, local);
  if (!contour) return contour;
  for (auto& point : *contour) point += origin;
  return contour;
}

}  // namespace unfurl::vision
