#include "unfurl/vision/render.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::vision {
namespace {

void draw_marker(cv::Mat& image, cv::Point2f at, const Marker& marker, const cv::Scalar& rim) {
  cv::circle(image, at, 7, marker.colour_bgr, cv::FILLED, cv::LINE_AA);
  cv::circle(image, at, 7, rim, 1, cv::LINE_AA);
  if (!marker.label.empty()) {
    cv::putText(image, marker.label, at + cv::Point2f(10, -8), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
}

}  // namespace

cv::Mat render_view(const Eigen::Matrix3Xd& positions_m,
                    const std::vector<std::array<int, 3>>& triangles,
                    const std::vector<Marker>& markers, const ViewOptions& options) {
  const Eigen::Vector3d forward = options.view_direction.normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(forward) * forward;
  if (up.norm() < 1e-9) up = Eigen::Vector3d::UnitY();
  up.normalize();
  const Eigen::Vector3d right = forward.cross(up);
  // Fit everything (cloth and markers) into the image with a common scale.
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  auto extend = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d q(p.dot(right), p.dot(up));
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  };
  for (Eigen::Index v = 0; v < positions_m.cols(); ++v) extend(positions_m.col(v));
  for (const auto& m : markers) extend(m.position_m);
  const Eigen::Vector2d span = (hi - lo).cwiseMax(1e-6);
  const double usable_w = options.width_px * (1 - 2 * options.margin);
  const double usable_h = options.height_px * (1 - 2 * options.margin) - 24;  // caption line
  const double scale = std::min(usable_w / span.x(), usable_h / span.y());
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  auto pixel = [&](const Eigen::Vector3d& p) {
    return cv::Point2f(float(options.width_px / 2.0 + scale * (p.dot(right) - centre.x())),
                       float(options.height_px / 2.0 + 12 - scale * (p.dot(up) - centre.y())));
  };

  cv::Mat image(options.height_px, options.width_px, CV_8UC3, cv::Scalar(60, 150, 70));
  std::vector<int> order(triangles.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> depth(triangles.size());
  for (size_t k = 0; k < triangles.size(); ++k) {
    const auto& t = triangles[k];
    depth[k] = (positions_m.col(t[0]) + positions_m.col(t[1]) + positions_m.col(t[2])).dot(forward);
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) { return depth[a] > depth[b]; });
  const Eigen::Vector3d light = (-forward + 0.6 * up + 0.3 * right).normalized();
  for (int k : order) {
    const auto& t = triangles[k];
    const Eigen::Vector3d a = positions_m.col(t[0]), b = positions_m.col(t[1]),
                          c = positions_m.col(t[2]);
    Eigen::Vector3d normal = (b - a).cross(c - a);
    if (normal.norm() < 1e-14) continue;
    normal.normalize();
    const double shade = 0.35 + 0.65 * std::abs(normal.dot(light));  // cloth is two-sided
    const cv::Point corners[3] = {pixel(a), pixel(b), pixel(c)};
    const cv::Scalar cloth(200 * shade, 190 * shade, 235 * shade);
    cv::fillConvexPoly(image, corners, 3, cloth, cv::LINE_AA);
    cv::polylines(image, std::vector<cv::Point>(corners, corners + 3), true,
                  cv::Scalar(120 * shade, 110 * shade, 150 * shade), 1, cv::LINE_AA);
  }
  for (const auto& m : markers) draw_marker(image, pixel(m.position_m), m, cv::Scalar(0, 0, 0));
  // Scale bar: 10 cm.
  const int bar_px = int(std::lround(0.1 * scale));
  const cv::Point bar0(12, options.height_px - 14), bar1(12 + bar_px, options.height_px - 14);
  cv::line(image, bar0, bar1, cv::Scalar(255, 255, 255), 2);
  cv::putText(image, "10 cm", bar1 + cv::Point(6, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  if (!options.caption.empty()) {
    cv::putText(image, options.caption, cv::Point(10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  return image;
}

cv::Mat render_value_map(const Eigen::Matrix3Xd& rest_m,
                         const std::vector<std::array<int, 3>>& triangles,
                         const Eigen::VectorXd& value, const std::vector<Marker>& markers,
                         const std::string& caption, const std::string& unit, int width_px,
                         int height_px) {
  const int bar_w = 70;
  const Eigen::Vector2d lo = rest_m.topRows<2>().rowwise().minCoeff();
  const Eigen::Vector2d hi = rest_m.topRows<2>().rowwise().maxCoeff();
  const Eigen::Vector2d span = (hi - lo).cwiseMax(1e-6);
  const double scale = std::min((width_px - bar_w - 40) / span.x(), (height_px - 70) / span.y());
  auto pixel = [&](const Eigen::Vector3d& p) {
    return cv::Point(int(20 + scale * (p.x() - lo.x())),
                     int(height_px - 20 - scale * (p.y() - lo.y())));
  };
  const double v_lo = value.minCoeff(), v_hi = std::max(value.maxCoeff(), v_lo + 1e-9);
  cv::Mat gray(1, 256, CV_8UC1), colours;
  for (int k = 0; k < 256; ++k) gray.at<uint8_t>(0, k) = uint8_t(k);
  cv::applyColorMap(gray, colours, cv::COLORMAP_VIRIDIS);
  auto colour_of = [&](double v) {
    const int k = std::clamp(int(255 * (v - v_lo) / (v_hi - v_lo)), 0, 255);
    const cv::Vec3b c = colours.at<cv::Vec3b>(0, k);
    return cv::Scalar(c[0], c[1], c[2]);
  };
  cv::Mat image(height_px, width_px, CV_8UC3, cv::Scalar(40, 40, 40));
  for (const auto& t : triangles) {
    const cv::Point corners[3] = {pixel(rest_m.col(t[0])), pixel(rest_m.col(t[1])),
                                  pixel(rest_m.col(t[2]))};
    cv::fillConvexPoly(image, corners, 3, colour_of((value[t[0]] + value[t[1]] + value[t[2]]) / 3),
                       cv::LINE_AA);
  }
  for (const auto& m : markers) {
    draw_marker(image, pixel(m.position_m), m, cv::Scalar(255, 255, 255));
  }
  const int x0 = width_px - bar_w + 5, y0 = 50, y1 = height_px - 30;
  for (int y = y0; y <= y1; ++y) {
    cv::line(image, cv::Point(x0, y), cv::Point(x0 + 16, y),
             colour_of(v_hi - (v_hi - v_lo) * (y - y0) / double(y1 - y0)));
  }
  cv::putText(image, cat(std::round(v_hi * 100) / 100, " ", unit), cv::Point(x0 - 8, y0 - 8),
              cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::putText(image, cat(std::round(v_lo * 100) / 100), cv::Point(x0, y1 + 16),
              cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::putText(image, caption, cv::Point(10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return image;
}

Status write_png(const std::string& path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  if (image.empty() || !cv::imencode(".png", image, bytes)) {
    return Error{cat("Failed to encode ", path, " as PNG")};
  }
  return write_file_atomic(
      path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace unfurl::vision
