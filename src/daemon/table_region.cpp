#include "unfurl/daemon/table_region.hpp"

#include <array>
#include <opencv2/imgproc.hpp>

#include "unfurl/vision/silhouette.hpp"

namespace unfurl::daemon {

cv::Mat1b table_top_mask(const vision::PinholeCamera& camera, const robot::OrientedBox& table,
                         int margin_px) {
  const Eigen::Vector3d& half = table.half_extents_m;
  Eigen::Matrix3Xd corners(3, 4);
  corners.col(0) = table.pose * Eigen::Vector3d(-half.x(), -half.y(), half.z());
  corners.col(1) = table.pose * Eigen::Vector3d(half.x(), -half.y(), half.z());
  corners.col(2) = table.pose * Eigen::Vector3d(half.x(), half.y(), half.z());
  corners.col(3) = table.pose * Eigen::Vector3d(-half.x(), half.y(), half.z());
  const std::array<std::array<int, 3>, 2> triangles{{{0, 1, 2}, {0, 2, 3}}};
  cv::Mat1b mask = vision::render_silhouette(camera, corners, triangles);
  if (margin_px > 0) {
    const cv::Mat kernel = cv::getStructuringElement(
        cv::MORPH_ELLIPSE, cv::Size(2 * margin_px + 1, 2 * margin_px + 1));
    cv::dilate(mask, mask, kernel);
  }
  return mask;
}

}  // namespace unfurl::daemon
