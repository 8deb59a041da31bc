#include "unfurl/plan/lay_down.hpp"

#include <algorithm>
#include <cmath>

#include "unfurl/core/strings.hpp"

namespace unfurl::plan {

namespace {

constexpr double kMinSeparationM = 1e-3;
constexpr double kHeightToleranceM = 0.01;

}  // namespace

const char* to_string(LayDownWay way) {
  return way == LayDownWay::draw_back ? "draw back" : "side drag";
}

bool over_table_top(const robot::OrientedBox& table, const Eigen::Vector3d& point_m,
                    double inset_m) {
  const Eigen::Vector3d in_box = table.pose.inverse() * point_m;
  return std::abs(in_box.x()) <= table.half_extents_m.x() - inset_m &&
         std::abs(in_box.y()) <= table.half_extents_m.y() - inset_m;
}

double in_from_near_edge_m(const robot::OrientedBox& table, const Eigen::Vector3d& point_m) {
  return (table.pose.inverse() * point_m).x() + table.half_extents_m.x();
}

Result<LaidDown> lay_down(const Eigen::Matrix3Xd& hanging_m, int left_vertex, int right_vertex,
                          const robot::OrientedBox& table, const LayDownPlacement& placement,
                          LayDownWay way) {
  const int n = static_cast<int>(hanging_m.cols());
  if (left_vertex < 0 || left_vertex >= n || right_vertex < 0 || right_vertex >= n) {
    return Error{cat("lay_down: grasped vertices (", left_vertex, ", ", right_vertex,
                     ") out of range for ", n, " vertices")};
  }
  if (left_vertex == right_vertex) {
    return Error{cat("lay_down: both grippers hold vertex ", left_vertex)};
  }
  if (!hanging_m.allFinite()) return Error{"lay_down: hanging positions are not all finite"};
  const Eigen::Vector3d left = hanging_m.col(left_vertex), right = hanging_m.col(right_vertex);
  if (std::abs(left.z() - right.z()) > kHeightToleranceM) {
    return Error{cat("lay_down: grippers at heights ", left.z(), " and ", right.z(),
                     " m; a two-point hang holds them level")};
  }
  Eigen::Vector3d lateral(left.x() - right.x(), left.y() - right.y(), 0);
  const double separation = lateral.norm();
  if (separation < kMinSeparationM) {
    return Error{cat("lay_down: grippers ", separation, " m apart (vertices ", left_vertex, ", ",
                     right_vertex, ")")};
  }
  lateral /= separation;
  const Eigen::Vector3d midpoint = (left + right) / 2;
  // Table-top frame: origin at the middle of the near edge on the top surface.
  const Eigen::Vector3d& half = table.half_extents_m;
  LaidDown out;
  out.way = way;
  out.depth_m = (midpoint.z() - hanging_m.row(2).array()).maxCoeff();
  // Side drag: how far the layout moves away from the near edge so that the cloth beyond the
  // left gripper stays on the table (LayDownPlacement::side_cloth_near_edge_margin_m).
  double side_shift_m = 0;
  if (way == LayDownWay::side_drag) {
    double farthest_left_m = 0;  // along the lateral axis, towards the left gripper
    for (int v = 0; v < n; ++v) {
      farthest_left_m = std::max(farthest_left_m, (hanging_m.col(v) - midpoint).dot(lateral));
    }
    const double needed_m =
        std::max(placement.side_cloth_near_edge_margin_m - separation / 2 + farthest_left_m,
                 placement.side_near_gripper_min_m) -
        placement.side_near_edge_margin_m;
    const double room_m =
        placement.side_far_gripper_max_m - placement.side_near_edge_margin_m - separation;
    side_shift_m = std::clamp(needed_m, 0.0, std::max(0.0, room_m));
    // The left gripper holds the cloth separation/2 along: what lies beyond it lies that much
    // nearer the robot, however far the layout moved.
    out.near_overhang_m = std::max(0.0, farthest_left_m - separation / 2);
  }
  out.positions_m.resize(3, n);
  out.on_table.assign(size_t(n), 1);
  for (int v = 0; v < n; ++v) {
    const Eigen::Vector3d relative = hanging_m.col(v) - midpoint;
    const double depth = -relative.z();
    const double along = relative.dot(lateral);
    const Eigen::Vector3d in_box =
        way == LayDownWay::draw_back
            ? Eigen::Vector3d(-half.x() + placement.near_edge_margin_m + depth,
                              placement.lateral_offset_m + along, half.z())
            : Eigen::Vector3d(-half.x() + placement.side_near_edge_margin_m + side_shift_m +
                                  separation / 2 - along,
                              half.y() - placement.side_edge_margin_m - (out.depth_m - depth),
                              half.z());
    out.positions_m.col(v) = table.pose * in_box;
    if (in_box.x() < -half.x() || in_box.x() > half.x() || std::abs(in_box.y()) > half.y()) {
      out.on_table[size_t(v)] = 0;
      ++out.off_table_count;
    }
  }
  out.separation_m = separation;
  out.left_gripper_m = out.positions_m.col(left_vertex);
  out.right_gripper_m = out.positions_m.col(right_vertex);
  return out;
}

Result<LaidDown> lay_down(const std::vector<float>& hanging_m, int left_vertex, int right_vertex,
                          const robot::OrientedBox& table, const LayDownPlacement& placement,
                          LayDownWay way) {
  if (hanging_m.size() % 3 != 0) {
    return Error{cat("lay_down: ", hanging_m.size(), " position values are not 3 per vertex")};
  }
  const Eigen::Matrix3Xd positions =
      Eigen::Map<const Eigen::Matrix3Xf>(hanging_m.data(), 3, Eigen::Index(hanging_m.size() / 3))
          .cast<double>();
  return lay_down(positions, left_vertex, right_vertex, table, placement, way);
}

}  // namespace unfurl::plan
