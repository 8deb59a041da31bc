// From a garment mask to the contour the §IV-C alignment compares. Observed frames (through
// segment_garment) and predicted silhouettes (through render_silhouette) both come here, so
// both contours are made the same way.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "unfurl/core/result.hpp"

namespace unfurl::vision {

// Pixel coordinates (u, v), pixel centres at integers.
using Contour = std::vector<Eigen::Vector2d>;

struct ContourOptions {
  int points = 100;  // M, the number of samples
  // The left gripper's image point: the contour is opened at the contour point nearest to it.
  Eigen::Vector2d start_px = Eigen::Vector2d::Zero();
  // The right gripper's image point, when it holds the garment too: the contour then ends at
  // the contour point nearest to it.
  std::optional<Eigen::Vector2d> end_px;
  // The pixel chain is first simplified to a polygon within this distance (cv::approxPolyDP;
  // 0 = off). A staircase of pixel steps is up to 8% longer than the edge it approximates, and
  // more so on diagonals, so arc length along the raw chain is not uniform along the garment's
  // edge; the simplified polygon keeps corners and measures length right.
  double simplify_px = 1.0;
  // The contour opens where it leaves the left gripper's zone, the points within the nearest
  // distance + gripper_zone_px of its image point, and (with end_px) closes where it enters the
  // right gripper's. Where a gripper was masked out, its exclusion circle cuts a notch whose
  // points are all about equally near the gripper, so "the nearest point" alone would land
  // anywhere on it; the zone rule skips the notch in observed and predicted masks alike (3 px
  // covers the notch's pixelisation and a gripper point a pixel off the circle's centre). A
  // gripper on the outline moves the ends by about the zone; one at distance d from a straight
  // edge by √(2·d·zone). 0 = exactly the nearest points.
  double gripper_zone_px = 3.0;
};

// The outer contour of the mask's largest blob (cv::findContours), resampled to M points
// uniformly in arc length.
//
// Orientation rule: the contour runs counter-clockwise as seen in the image (x right, y down),
// i.e. from the left gripper down the garment's image-left side, along the bottom and up its
// image-right side. The robot's left gripper is on the image's left (the head looks forward),
// so with both grippers holding at the top this is the hanging part of the outline from the
// left gripper to the right one, and the top edge between the grippers is left out.
// - With `end_px`: point 0 is at the left gripper, point M−1 at the right one (each at the edge
//   of its gripper zone, see gripper_zone_px), spacing L/(M−1).
// - Without: the closed outline, point 0 at the left gripper, spacing L/M, so the point after
//   M−1 would be point 0 again.
// Errors: an empty mask or one without a region, fewer than 3 points asked for, both gripper
// points at the same contour point.
Result<Contour> extract_contour(const cv::Mat1b& mask, const ContourOptions& options);

// The lowest garment pixel (largest v; the middle of the lowest row's garment pixels), or
// nothing for an empty mask.
std::optional<Eigen::Vector2d> lowest_mask_point(const cv::Mat1b& mask);
// The same, followed down into `unopened` (the segmentation without its opening): an opening of
// k pixels shaves a tip of angle θ by about k/(2·tan(θ/2)) — 6 px for 45°, a centimetre at the
// hang's distance, more than the jaws' half-width — so the tip is looked for in `unopened`
// below the opened mask's lowest pixel, within `window_px` of it across and down. Nothing for
// an empty `opened`.
std::optional<Eigen::Vector2d> lowest_tip_point(const cv::Mat1b& opened, const cv::Mat1b& unopened,
                                                int window_px = 12);

// A run of mask pixels on one row: columns [first, last].
struct RowRun {
  int row = 0, first = 0, last = 0;
  double centre() const { return 0.5 * (first + last); }
  int width() const { return last - first + 1; }
};
// The garment pixel on `near_px`'s row nearest to it, at least `inset_px` inside its run (the
// run's middle when it is narrower than twice that), with the run; nothing when the row is
// outside the mask or has no garment pixel. Where the free gripper takes a hang at a chosen
// height (unfurld's below-holder grasp).
struct RowPoint {
  Eigen::Vector2d px;
  RowRun run;
};
std::optional<RowPoint> nearest_on_row(const cv::Mat1b& mask, const Eigen::Vector2d& near_px,
                                       int inset_px);
// Every run of garment pixels on `row`, left to right (none outside the mask).
std::vector<RowRun> row_runs(const cv::Mat1b& mask, int row);

// Length of a contour as a polyline (open: first to last point).
double contour_length(const Contour& contour);

}  // namespace unfurl::vision
