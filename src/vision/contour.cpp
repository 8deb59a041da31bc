#include "unfurl/vision/contour.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "unfurl/core/strings.hpp"

namespace unfurl::vision {

namespace {

// A closed polyline with its cumulative arc length: cumulative[i] is the length from point 0
// to point i, cumulative[n] the whole perimeter.
struct ClosedPolyline {
  std::vector<Eigen::Vector2d> points;
  std::vector<double> cumulative;

  double perimeter() const { return cumulative.back(); }

  explicit ClosedPolyline(std::vector<Eigen::Vector2d> input) : points(std::move(input)) {
    cumulative.resize(points.size() + 1, 0.0);
    for (size_t i = 0; i < points.size(); ++i) {
      cumulative[i + 1] = cumulative[i] + (next(i) - points[i]).norm();
    }
  }

  const Eigen::Vector2d& next(size_t i) const { return points[(i + 1) % points.size()]; }

  struct Nearest {
    double s = 0;         // arc length
    double distance = 0;  // from the target
  };

  // The polyline point nearest to `target` (brute force over the segments: contours have a few
  // hundred vertices after simplification and this runs twice per contour).
  Nearest nearest(const Eigen::Vector2d& target) const {
    double best_distance = INFINITY, best_s = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector2d a = points[i], ab = next(i) - a;
      const double length2 = ab.squaredNorm();
      const double t = length2 > 0 ? std::clamp((target - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
      const double distance = (a + t * ab - target).squaredNorm();
      if (distance < best_distance) {
        best_distance = distance;
        best_s = cumulative[i] + t * (cumulative[i + 1] - cumulative[i]);
      }
    }
    return {best_s, std::sqrt(best_distance)};
  }

  // Walking from arc length s in `direction` (+1 = along the contour, −1 = against it), the
  // last arc length still within `radius` of `centre` (found to ~1e-6 px by bisection after
  // 0.25 px steps). s itself when the whole contour lies within the radius.
  double leave_disc(double s, int direction, const Eigen::Vector2d& centre, double radius) const {
    constexpr double kStepPx = 0.25;
    double inside = s;
    for (double walked = kStepPx; walked < perimeter(); walked += kStepPx) {
      const double ahead = s + direction * walked;
      if ((at(ahead) - centre).norm() > radius) {
        double a = inside, b = ahead;
        for (int k = 0; k < 20; ++k) {
          const double middle = (a + b) / 2;
          ((at(middle) - centre).norm() > radius ? b : a) = middle;
        }
        return a;
      }
      inside = ahead;
    }
    return s;
  }

  double wrap(double s) const {
    s = std::fmod(s, perimeter());
    return s < 0 ? s + perimeter() : s;
  }

  Eigen::Vector2d at(double s) const {
    s = wrap(s);
    // The segment i with cumulative[i] <= s < cumulative[i + 1].
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), s);
    const size_t i =
        std::min(static_cast<size_t>(std::max<std::ptrdiff_t>(it - cumulative.begin() - 1, 0)),
                 points.size() - 1);
    const double length = cumulative[i + 1] - cumulative[i];
    const double t = length > 0 ? (s - cumulative[i]) / length : 0.0;
    return points[i] + t * (next(i) - points[i]);
  }
};

// Twice the signed area in image coordinates; negative = counter-clockwise on screen (y down).
double signed_area2(const std::vector<cv::Point>& contour) {
  double sum = 0;
  for (size_t i = 0; i < contour.size(); ++i) {
    const cv::Point& a = contour[i];
    const cv::Point& b = contour[(i + 1) % contour.size()];
    sum += static_cast<double>(a.x) * b.y - static_cast<double>(b.x) * a.y;
  }
  return sum;
}

}  // namespace

Result<Contour> extract_contour(const cv::Mat1b& mask, const ContourOptions& options) {
  if (options.points < 3) {
    return Error{cat("extract_contour: points: need at least 3, got ", options.points)};
  }
  if (mask.empty()) return Error{"extract_contour: the mask is empty (no image)"};
  std::vector<std::vector<cv::Point>> contours;
  // Any non-zero pixel counts; the mask is not modified (OpenCV ≥ 3.2).
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const std::vector<cv::Point>* outer = nullptr;
  double outer_area = 0;
  for (const auto& contour : contours) {
    const double area = std::abs(signed_area2(contour));
    if (!outer || area > outer_area) outer = &contour, outer_area = area;
  }
  if (!outer || outer->size() < 2) {
    return Error{
        cat("extract_contour: no garment region in the ", mask.cols, "×", mask.rows, " mask")};
  }
  std::vector<cv::Point2f> chain;
  if (options.simplify_px > 0 && outer->size() > 2) {
    cv::approxPolyDP(*outer, chain, options.simplify_px, true);
  } else {
    chain.assign(outer->begin(), outer->end());
  }
  std::vector<Eigen::Vector2d> points;
  points.reserve(chain.size());
  for (const auto& p : chain) points.emplace_back(p.x, p.y);
  if (signed_area2(*outer) > 0) std::reverse(points.begin(), points.end());
  const ClosedPolyline polyline(std::move(points));

  const int m = options.points;
  // The contour point nearest a gripper is ill-defined where the gripper was masked out: every
  // point of the notch its exclusion circle cuts is about equally near. So the contour starts
  // where it leaves the gripper's zone (nearest distance + gripper_zone_px) going forward, and
  // ends where it enters the right gripper's zone; notch and all lie outside the open contour,
  // the same for an observed and a predicted mask.
  const auto near_start = polyline.nearest(options.start_px);
  const bool zones = options.gripper_zone_px > 0;
  const double start =
      zones ? polyline.wrap(polyline.leave_disc(near_start.s, +1, options.start_px,
                                                near_start.distance + options.gripper_zone_px))
            : near_start.s;
  Contour out;
  out.reserve(m);
  if (options.end_px) {
    const auto near_end = polyline.nearest(*options.end_px);
    const double end = zones ? polyline.leave_disc(near_end.s, -1, *options.end_px,
                                                   near_end.distance + options.gripper_zone_px)
                             : near_end.s;
    const double length = polyline.wrap(end - start);
    if (length < 1e-9 || length > polyline.perimeter() - 1e-9) {
      return Error{cat("extract_contour: the left gripper (", options.start_px.transpose(),
                       ") and the right gripper (", options.end_px->transpose(),
                       ") are nearest to the same contour point")};
    }
    for (int k = 0; k < m; ++k) out.push_back(polyline.at(start + length * k / (m - 1)));
  } else {
    for (int k = 0; k < m; ++k) out.push_back(polyline.at(start + polyline.perimeter() * k / m));
  }
  return out;
}

std::optional<Eigen::Vector2d> lowest_mask_point(const cv::Mat1b& mask) {
  for (int row = mask.rows - 1; row >= 0; --row) {
    const uchar* pixels = mask.ptr<uchar>(row);
    long sum = 0, count = 0;
    for (int col = 0; col < mask.cols; ++col) {
      if (pixels[col]) sum += col, ++count;
    }
    if (count > 0) return Eigen::Vector2d(static_cast<double>(sum) / count, row);
  }
  return std::nullopt;
}

std::vector<RowRun> row_runs(const cv::Mat1b& mask, int row) {
  std::vector<RowRun> runs;
  if (row < 0 || row >= mask.rows) return runs;
  const uchar* pixels = mask.ptr<uchar>(row);
  for (int u = 0; u < mask.cols;) {
    if (!pixels[u]) {
      ++u;
      continue;
    }
    int end = u;
    while (end + 1 < mask.cols && pixels[end + 1]) ++end;
    runs.push_back({row, u, end});
    u = end + 1;
  }
  return runs;
}

std::optional<RowPoint> nearest_on_row(const cv::Mat1b& mask, const Eigen::Vector2d& near_px,
                                       int inset_px) {
  const int row = static_cast<int>(std::lround(near_px.y()));
  std::optional<RowPoint> best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const RowRun& run : row_runs(mask, row)) {
    const double inset = std::min<double>(inset_px, 0.5 * (run.last - run.first));
    const double u = std::clamp(near_px.x(), run.first + inset, run.last - inset);
    if (const double distance = std::abs(u - near_px.x()); distance < best_distance) {
      best_distance = distance;
      best = RowPoint{Eigen::Vector2d(u, row), run};
    }
  }
  return best;
}

std::optional<Eigen::Vector2d> lowest_tip_point(const cv::Mat1b& opened, const cv::Mat1b& unopened,
                                                int window_px) {
  const auto lowest = lowest_mask_point(opened);
  if (!lowest || unopened.size() != opened.size()) return lowest;
  const int u0 = static_cast<int>(std::lround(lowest->x()));
  const int v0 = static_cast<int>(lowest->y());
  const int first_col = std::max(0, u0 - window_px);
  const int last_col = std::min(unopened.cols - 1, u0 + window_px);
  // Downwards row by row while the unopened mask goes on beneath the last row's pixels, so a
  // separate speck below is not taken for the tip.
  Eigen::Vector2d tip = *lowest;
  int low_col = first_col, high_col = last_col;
  for (int v = v0 + 1; v <= std::min(unopened.rows - 1, v0 + window_px); ++v) {
    const uchar* pixels = unopened.ptr<uchar>(v);
    long sum = 0, count = 0;
    int row_low = last_col + 1, row_high = first_col - 1;
    for (int u = std::max(first_col, low_col - 1); u <= std::min(last_col, high_col + 1); ++u) {
      if (!pixels[u]) continue;
      sum += u;
      ++count;
      row_low = std::min(row_low, u);
      row_high = std::max(row_high, u);
    }
    if (count == 0) break;
    tip = Eigen::Vector2d(static_cast<double>(sum) / count, v);
    low_col = row_low;
    high_col = row_high;
  }
  return tip;
}

double contour_length(const Contour& contour) {
  double length = 0;
  for (size_t i = 1; i < contour.size(); ++i) length += (contour[i] - contour[i - 1]).norm();
  return length;
}

}  // namespace unfurl::vision
