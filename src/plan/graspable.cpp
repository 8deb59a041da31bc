#include "unfurl/plan/graspable.hpp"

#include <algorithm>
#include <cassert>
#include <numeric>

namespace unfurl::plan {

bool graspable_reference(const Eigen::MatrixXd& geodesic_m, const Eigen::Matrix3Xd& positions_m,
                         int vertex, const GraspabilityThresholds& thresholds) {
  const int n = static_cast<int>(positions_m.cols());
  assert(geodesic_m.rows() == n && geodesic_m.cols() == n && vertex >= 0 && vertex < n);
  for (int i = 0; i < n; ++i) {
    if (geodesic_m(i, vertex) > thresholds.geodesic_m &&
        (positions_m.col(i) - positions_m.col(vertex)).norm() < thresholds.euclidean_m) {
      return false;
    }
  }
  return true;
}

GraspabilityChecker::GraspabilityChecker(const Eigen::MatrixXd& geodesic_m,
                                         GraspabilityThresholds thresholds)
    : geodesic_m_(geodesic_m), thresholds_(thresholds) {
  assert(geodesic_m.rows() == geodesic_m.cols());
}

const std::vector<uint8_t>& GraspabilityChecker::graspable(const Eigen::Matrix3Xd& positions_m) {
  const int n = vertex_count();
  assert(positions_m.cols() == n);
  // Sorted along the axis of largest extent: a two-point hang lies in one vertical plane and a
  // laid-down garment in the table's, so along one axis every vertex may be at the same place.
  int axis = 0;
  if (n > 0) {
    const Eigen::Vector3d extent =
        positions_m.rowwise().maxCoeff() - positions_m.rowwise().minCoeff();
    extent.maxCoeff(&axis);
  }
  order_.resize(size_t(n));
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(), [&](int a, int b) {
    return positions_m(axis, a) < positions_m(axis, b) ||
           (positions_m(axis, a) == positions_m(axis, b) && a < b);
  });
  sorted_.resize(size_t(n));
  for (int k = 0; k < n; ++k) sorted_[size_t(k)] = positions_m(axis, order_[size_t(k)]);
  flags_.assign(size_t(n), 1);

  const double d1 = thresholds_.geodesic_m, d2 = thresholds_.euclidean_m;
  // Only vertices less than d₂ from s along the axis can be within d₂ of it; the window [lo, hi) of
  // the sorted order slides with s.
  int lo = 0, hi = 0;
  for (int k = 0; k < n; ++k) {
    const int s = order_[size_t(k)];
    const double xs = sorted_[size_t(k)];
    while (sorted_[size_t(lo)] <= xs - d2) ++lo;
    while (hi < n && sorted_[size_t(hi)] < xs + d2) ++hi;
    const auto column = geodesic_m_.col(s);
    const Eigen::Vector3d ps = positions_m.col(s);
    for (int m = lo; m < hi; ++m) {
      const int i = order_[size_t(m)];
      if (column(i) > d1 && (positions_m.col(i) - ps).norm() < d2) {
        flags_[size_t(s)] = 0;
        break;
      }
    }
  }
  return flags_;
}

std::vector<int> graspable_vertices(const Eigen::MatrixXd& geodesic_m,
                                    const Eigen::Matrix3Xd& positions_m,
                                    const GraspabilityThresholds& thresholds) {
  GraspabilityChecker checker(geodesic_m, thresholds);
  const auto& flags = checker.graspable(positions_m);
  std::vector<int> out;
  for (int s = 0; s < int(flags.size()); ++s) {
    if (flags[size_t(s)]) out.push_back(s);
  }
  return out;
}

}  // namespace unfurl::plan
