// The per-point features θ of §IV-C that DTW compares: weighted (x, y, dx/ds, dy/ds, d²x/ds²,
// d²y/ds²) of an open contour, stored as float in structure-of-arrays form for the vectorised
// DTW kernels (dtw.hpp).
//
// Input contract (what vision produces): M points, ordered, uniformly resampled in arc length,
// open, starting at the left gripper and ending at the right gripper; pixels or metres (the
// weights carry the units).
//
// Example usage:
//   const auto observed = align::compute_features(contour_px, weights);
//   const double cost = align::dtw_cost(predicted, observed, {});
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

namespace unfurl::align {

// Weights of the three feature pairs in θ. The paper gives no values; these defaults are
// starting points for contours in pixels at a few hundred points per contour (spacing of a few
// pixels), to be replaced by the maximum-likelihood fit of issue #4 (firmware-config/
// estimator.yaml):
// - position 1: one pixel of misplacement costs 1;
// - first derivative 10: the tangent is a unit vector, so a reversed tangent (|Δ| = 2) costs
//   as much as 20 px of misplacement — corners and sides must line up;
// - second derivative 50: the curvature vector is 1/radius (1/px); a sharp corner sampled at
//   ~4 px (κ ≈ 0.3/px) weighs ~15 px, while pixel jitter on straight edges (|Δκ| ≲ 0.05/px)
//   stays at a few px.
// For contours in metres, scale position by ~1/pixel size and second_derivative by the pixel
// size (first_derivative is unitless).
struct FeatureWeights {
  double position = 1.0;
  double first_derivative = 10.0;
  double second_derivative = 50.0;
};

// θ for every point of one contour. Feature f of point i is `feature(f)[i]`, f in the order
// (x, y, dx/ds, dy/ds, d²x/ds², d²y/ds²). Each feature array is followed by kPadding zero floats
// so that vector kernels may load whole registers past the last point.
struct ContourFeatures {
  static constexpr int kFeatureCount = 6;
  static constexpr int kPadding = 16;

  int point_count = 0;
  int stride = kPadding;  // floats from one feature's array to the next's
  std::vector<float> values = std::vector<float>(kFeatureCount * kPadding, 0.0f);

  const float* feature(int f) const { return values.data() + static_cast<size_t>(f) * stride; }
  float* feature(int f) { return values.data() + static_cast<size_t>(f) * stride; }
  float at(int point, int f) const { return feature(f)[point]; }

  // Features given directly, one row θ per point (tests, hand-made cases).
  static ContourFeatures from_rows(std::span<const std::array<float, kFeatureCount>> rows);
};

// θ of §IV-C for `contour` (M ≥ 1 finite points; throws std::invalid_argument otherwise: a
// contour with NaNs is a bug upstream, not an observation).
//
// Positions are taken relative to the midpoint of the first and last points (the two
// grippers), so that contours from different images, or a simulated one projected with other
// gripper positions, are compared in the grippers' frame — the paper's silhouettes are aligned
// with the grippers at known image points. Using the midpoint rather than one gripper shares any
// gripper misplacement between both ends.
//
// s is the true arc length: the spacing h is the polyline's length / (M − 1), so dx/ds is the
// unit tangent and d²x/ds² the curvature vector, independent of M on smooth contours (at sharp
// corners the sampled curvature grows like 1/h — fit the weights at the working M).
// Derivatives: central differences inside; at the open ends dx/ds is the one-sided
// second-order difference (−3p₀ + 4p₁ − p₂)/(2h) (mirrored at the last point) and d²x/ds² repeats
// its neighbour's value (a one-sided second difference amplifies pixel noise ~4×). With M = 2
// the tangent is the chord and the curvature 0; with M = 1 (or zero length) both are 0.
ContourFeatures compute_features(std::span<const Eigen::Vector2d> contour,
                                 const FeatureWeights& weights = {});

}  // namespace unfurl::align
