#include "unfurl/align/contour_features.hpp"

#include <stdexcept>
#include <string>

namespace unfurl::align {

ContourFeatures ContourFeatures::from_rows(std::span<const std::array<float, kFeatureCount>> rows) {
  ContourFeatures features;
  features.point_count = static_cast<int>(rows.size());
  features.stride = features.point_count + kPadding;
  features.values.assign(static_cast<size_t>(kFeatureCount) * features.stride, 0.0f);
  for (int i = 0; i < features.point_count; ++i) {
    for (int f = 0; f < kFeatureCount; ++f) features.feature(f)[i] = rows[i][f];
  }
  return features;
}

ContourFeatures compute_features(std::span<const Eigen::Vector2d> contour,
                                 const FeatureWeights& weights) {
  const int m = static_cast<int>(contour.size());
  if (m < 1) throw std::invalid_argument("compute_features: empty contour");
  for (int i = 0; i < m; ++i) {
    if (!contour[i].allFinite()) {
      throw std::invalid_argument("compute_features: point " + std::to_string(i) +
                                  " is not finite");
    }
  }
  double length = 0;
  for (int i = 1; i < m; ++i) length += (contour[i] - contour[i - 1]).norm();
  const double h = m > 1 ? length / (m - 1) : 0.0;

  std::vector<Eigen::Vector2d> tangent(m, Eigen::Vector2d::Zero());
  std::vector<Eigen::Vector2d> curvature(m, Eigen::Vector2d::Zero());
  if (h > 0 && m == 2) {
    tangent[0] = tangent[1] = (contour[1] - contour[0]) / h;
  } else if (h > 0) {
    for (int i = 1; i + 1 < m; ++i) {
      tangent[i] = (contour[i + 1] - contour[i - 1]) / (2 * h);
      curvature[i] = (contour[i + 1] - 2 * contour[i] + contour[i - 1]) / (h * h);
    }
    tangent[0] = (-3 * contour[0] + 4 * contour[1] - contour[2]) / (2 * h);
    tangent[m - 1] = (3 * contour[m - 1] - 4 * contour[m - 2] + contour[m - 3]) / (2 * h);
    curvature[0] = curvature[1];
    curvature[m - 1] = curvature[m - 2];
  }

  const Eigen::Vector2d origin = (contour[0] + contour[m - 1]) / 2;
  ContourFeatures features;
  features.point_count = m;
  features.stride = m + ContourFeatures::kPadding;
  features.values.assign(static_cast<size_t>(ContourFeatures::kFeatureCount) * features.stride,
                         0.0f);
  for (int i = 0; i < m; ++i) {
    const Eigen::Vector2d position = contour[i] - origin;
    const double row[ContourFeatures::kFeatureCount] = {
        weights.position * position.x(),
        weights.position * position.y(),
        weights.first_derivative * tangent[i].x(),
        weights.first_derivative * tangent[i].y(),
        weights.second_derivative * curvature[i].x(),
        weights.second_derivative * curvature[i].y()};
    for (int f = 0; f < ContourFeatures::kFeatureCount; ++f) {
      features.feature(f)[i] = static_cast<float>(row[f]);
    }
  }
  return features;
}

}  // namespace unfurl::align
