#include "unfurl/plan/grasp_targets.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "unfurl/core/strings.hpp"
#include "unfurl/robot/reach.hpp"
#include "unfurl/vision/measure.hpp"
#include "unfurl/vision/silhouette.hpp"

namespace unfurl::plan {

namespace {

// The unit direction on the table plane from contour point j into the garment: across the
// contour's local tangent, to the side where the observed mask is (a few pixels out); nothing when
// neither side or both are (a one-pixel sliver, a contour point on the image border).
std::optional<Eigen::Vector3d> inward_direction(const vision::PinholeCamera& camera,
                                                const vision::Plane& table,
                                                const vision::Contour& contour, int j,
                                                const cv::Mat1b& mask) {
  const int m = int(contour.size());
  if (m < 5) return std::nullopt;
  const Eigen::Vector2d tangent = contour[size_t((j + 2) % m)] - contour[size_t((j - 2 + m) % m)];
  if (tangent.norm() < 1e-9) return std::nullopt;
  const Eigen::Vector2d normal = Eigen::Vector2d(-tangent.y(), tangent.x()).normalized();
  const Eigen::Vector2d at = contour[size_t(j)];
  const auto inside = [&](const Eigen::Vector2d& p) {
    const int x = int(std::lround(p.x())), y = int(std::lround(p.y()));
    return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask(y, x) != 0;
  };
  for (double px : {3.0, 5.0, 8.0}) {
    const bool plus = inside(at + px * normal), minus = inside(at - px * normal);
    if (plus == minus) continue;
    const Eigen::Vector2d towards = at + (plus ? px : -px) * normal;
    const auto from = vision::table_point(camera, at, table);
    const auto to = vision::table_point(camera, towards, table);
    if (!from || !to || (*to - *from).norm() < 1e-9) return std::nullopt;
    return (*to - *from).normalized();
  }
  return std::nullopt;
}

// Where else a grasp at a point on the cloth's surface can be refused; null: nowhere.
struct GraspSiteChecks {
  std::function<bool(const Eigen::Vector3d& point_m)> on_table_top;
  std::function<bool(const Eigen::Vector3d& point_m)> in_reach;  // an IK solve: costly
};

// Moves `point_m` (on the table), when its pixel is less than half `inset_m` inside the observed
// mask or `checks` refuse it, to the nearest pixel at least `inset_m` inside the mask that they
// pass, as seen through `camera` (`depth_px`: the mask's distance transform); returns how far in
// pixels (0: not moved), or an error when no such pixel lies within `max_px`. Half, so that a
// point already inset from the contour (its depth a pixel's rounding short of the inset) stays
// where it is. Reach is checked on every other pixel of each axis only (GraspTargetOptions).
Result<double> onto_cloth(const vision::PinholeCamera& camera, const vision::Plane& table,
                          const cv::Mat1f& depth_px, double inset_m, double max_px,
                          const GraspSiteChecks& checks, Eigen::Vector3d& point_m) {
  const auto at = camera.project(point_m);
  if (!at) return Error{"behind the camera"};
  // The inset's length in pixels there (the table is seen obliquely: the longer of two
  // directions, so the point is at least inset_m inside either way).
  double needed_px = 0;
  for (const Eigen::Vector3d& step :
       {Eigen::Vector3d(inset_m, 0, 0), Eigen::Vector3d(0, inset_m, 0)}) {
    if (const auto to = camera.project(point_m + step))
      needed_px = std::max(needed_px, (*to - *at).norm());
  }
  const int cx = int(std::lround(at->x())), cy = int(std::lround(at->y()));
  const auto depth = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < depth_px.cols && y < depth_px.rows ? double(depth_px(y, x))
                                                                      : 0.0;
  };
  int off_top = 0, out_of_reach = 0;
  const auto passes = [&](const Eigen::Vector3d& p) {
    if (checks.on_table_top && !checks.on_table_top(p)) return ++off_top, false;
    if (checks.in_reach && !checks.in_reach(p)) return ++out_of_reach, false;
    return true;
  };
  if (depth(cx, cy) >= needed_px / 2 && passes(point_m)) return 0.0;
  struct Candidate {
    double distance_px;
    int x, y;
  };
  std::vector<Candidate> candidates;
  const int reach = int(std::ceil(max_px));
  for (int y = cy - reach; y <= cy + reach; ++y) {
    for (int x = cx - reach; x <= cx + reach; ++x) {
      if (checks.in_reach && (x % 2 != 0 || y % 2 != 0)) continue;
      const double d = std::hypot(x - at->x(), y - at->y());
      if (d <= max_px && depth(x, y) >= needed_px) candidates.push_back({d, x, y});
    }
  }
  std::stable_sort(
      candidates.begin(), candidates.end(),
      [](const Candidate& a, const Candidate& b) { return a.distance_px < b.distance_px; });
  for (const Candidate& c : candidates) {
    const auto moved = vision::table_point(camera, Eigen::Vector2d(c.x, c.y), table);
    if (!moved || !passes(*moved)) continue;
    point_m = *moved;
    return c.distance_px;
  }
  std::string refused;
  if (off_top > 0) refused = cat(off_top, " off the table top");
  if (out_of_reach > 0) refused += cat(refused.empty() ? "" : ", ", out_of_reach, " out of reach");
  return Error{cat("no cloth ", inset_m * 100, " cm deep within ", max_px, " px of (", at->x(),
                   ", ", at->y(), ")",
                   refused.empty() ? "" : cat(" that can be grasped (", refused, ")"))};
}

double contour_area_px(const vision::Contour& contour) {
  std::vector<cv::Point2f> points;
  points.reserve(contour.size());
  for (const Eigen::Vector2d& p : contour) points.emplace_back(float(p.x()), float(p.y()));
  return cv::contourArea(points);
}

Result<LocatedGrasp> locate(const vision::PinholeCamera& camera, const vision::Plane& table,
                            const LaidDown& laid, int vertex, robot::Side side, double yaw_rad,
                            const GraspParameters& grasp, const GraspTargetOptions& options,
                            const LocatedGrasps& contours, const cv::Mat1b& observed_mask,
                            const cv::Mat1f& depth_px) {
  LocatedGrasp out;
  out.vertex = vertex;
  if (vertex < 0 || vertex >= laid.positions_m.cols()) {
    return Error{cat("grasp targets: vertex ", vertex, " out of range")};
  }
  const auto projected = camera.project(laid.positions_m.col(vertex));
  if (!projected) {
    return Error{cat("grasp targets: vertex ", vertex, " is not in front of the camera")};
  }
  out.vertex_px = *projected;
  double nearest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < int(contours.predicted.size()); ++i) {
    const double d = (contours.predicted[size_t(i)] - out.vertex_px).norm();
    if (d < nearest) nearest = d, out.predicted_index = i;
  }
  out.vertex_to_contour_px = nearest;
  if (nearest > options.max_vertex_to_contour_px) {
    return Error{cat("grasp targets: vertex ", vertex, " projects ", nearest,
                     " px from the predicted contour (at most ", options.max_vertex_to_contour_px,
                     "): not on the garment's outline as seen")};
  }
  // The observed points the path pairs with the predicted one; the middle of them.
  int first = -1, last = -1;
  for (const auto& [i, j] : contours.alignment.path) {
    if (i != out.predicted_index) continue;
    if (first < 0) first = j;
    last = j;
  }
  out.observed_index = (first + last) / 2;
  Eigen::Vector2d observed_px = contours.observed[size_t(out.observed_index)];
  out.inside_outline = nearest > options.on_contour_px;
  if (out.inside_outline) {
    observed_px = out.vertex_px + (observed_px - contours.predicted[size_t(out.predicted_index)]);
  }
  const auto point = vision::table_point(camera, observed_px, table);
  if (!point) return Error{cat("grasp targets: vertex ", vertex, ": ", point.error().message)};
  out.edge_point_m = out.point_m = *point;
  if (options.inset_m > 0 && !out.inside_outline) {
    if (auto inward =
            inward_direction(camera, table, contours.observed, out.observed_index, observed_mask)) {
      out.point_m += options.inset_m * *inward;
    }
  }
  // `table` is the cloth's surface here; the grasp is from the table below it.
  const Eigen::Vector3d surface_to_grasp_m =
      -options.cloth_surface_m * table.normal + Eigen::Vector3d(0, 0, grasp.height_above_table_m);
  GraspSiteChecks checks;
  if (options.table_top) {
    checks.on_table_top = [&](const Eigen::Vector3d& p) {
      return over_table_top(*options.table_top, p, options.table_edge_inset_m);
    };
  }
  if (options.reachable) {
    checks.in_reach = [&](const Eigen::Vector3d& p) {
      return options.reachable(side, robot::grasp_pose_from_above(p + surface_to_grasp_m, yaw_rad));
    };
  }
  auto moved = onto_cloth(camera, table, depth_px, options.inset_m, options.max_onto_cloth_px,
                          checks, out.point_m);
  if (!moved) {
    return Error{cat("grasp targets: vertex ", vertex, ": ", moved.error().message)};
  }
  out.moved_onto_cloth_px = *moved;
  // Found on the cloth's surface; grasped from the table below it.
  out.point_m -= options.cloth_surface_m * table.normal;
  out.edge_point_m -= options.cloth_surface_m * table.normal;
  out.pose = robot::grasp_pose_from_above(
      out.point_m + Eigen::Vector3d(0, 0, grasp.height_above_table_m), yaw_rad);
  return out;
}

}  // namespace

std::vector<uint8_t> locatable_vertices(const vision::PinholeCamera& camera, const LaidDown& laid,
                                        std::span<const std::array<int, 3>> triangles,
                                        const GraspTargetOptions& options,
                                        std::span<const vision::MaskRegion> exclude) {
  std::vector<uint8_t> out(size_t(laid.positions_m.cols()), 0);
  vision::ContourOptions contour_options;
  contour_options.points = options.contour_points;
  const auto predicted =
      vision::predict_contour(camera, laid.positions_m, triangles, contour_options, exclude);
  if (!predicted) return out;
  for (Eigen::Index v = 0; v < laid.positions_m.cols(); ++v) {
    const auto px = camera.project(laid.positions_m.col(v));
    if (!px) continue;
    for (const Eigen::Vector2d& p : *predicted) {
      if ((p - *px).norm() <= options.max_vertex_to_contour_px) {
        out[size_t(v)] = 1;
        break;
      }
    }
  }
  return out;
}

Result<LocatedGrasps> locate_grasp_targets(const vision::PinholeCamera& camera,
                                           const vision::Plane& table, const LaidDown& laid,
                                           std::span<const std::array<int, 3>> triangles,
                                           const cv::Mat1b& observed_mask, GraspState next,
                                           const GraspParameters& grasp,
                                           const GraspTargetOptions& options,
                                           std::span<const vision::MaskRegion> exclude) {
  const auto start = camera.project(laid.left_gripper_m);
  if (!start) return Error{"grasp targets: where the left gripper let go is behind the camera"};
  vision::ContourOptions contour_options;
  contour_options.points = options.contour_points;
  contour_options.start_px = *start;
  LocatedGrasps out;
  auto predicted =
      vision::predict_contour(camera, laid.positions_m, triangles, contour_options, exclude);
  if (!predicted) {
    return Error{cat("grasp targets: predicted contour: ", predicted.error().message)};
  }
  auto observed = vision::extract_contour(observed_mask, contour_options);
  if (!observed) return Error{cat("grasp targets: observed contour: ", observed.error().message)};
  out.predicted = std::move(predicted).value();
  out.observed = std::move(observed).value();
  const double predicted_area_px = contour_area_px(out.predicted);
  const double observed_area_px = contour_area_px(out.observed);
  if (observed_area_px < options.min_area_ratio * predicted_area_px) {
    return Error{cat("grasp targets: the garment seen covers ", std::lround(observed_area_px),
                     " px, ", std::lround(100 * observed_area_px / predicted_area_px), "% of the ",
                     std::lround(predicted_area_px), " px predicted (min_area_ratio ",
                     options.min_area_ratio, "): it is not where it was laid down")};
  }
  const auto predicted_features = align::compute_features(out.predicted, options.weights);
  const auto observed_features = align::compute_features(out.observed, options.weights);
  out.alignment = align::dtw_align(predicted_features, observed_features, options.dtw);
  // Each mask pixel's distance to the nearest pixel off the garment (or the image's border).
  cv::Mat1b padded;
  cv::copyMakeBorder(observed_mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::Mat1f padded_depth;
  cv::distanceTransform(padded, padded_depth, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const cv::Mat1f depth_px = padded_depth(cv::Rect(1, 1, observed_mask.cols, observed_mask.rows));
  // A pixel of the laid cloth is where its ray meets the cloth's surface, not the table.
  vision::Plane surface = table;
  surface.point_m += options.cloth_surface_m * table.normal;
  auto left = locate(camera, surface, laid, next.left, robot::Side::left, grasp.left_yaw_rad, grasp,
                     options, out, observed_mask, depth_px);
  if (!left) return left.error();
  auto right = locate(camera, surface, laid, next.right, robot::Side::right, grasp.right_yaw_rad,
                      grasp, options, out, observed_mask, depth_px);
  if (!right) return right.error();
  out.left = *left;
  out.right = *right;
  return out;
}

}  // namespace unfurl::plan
