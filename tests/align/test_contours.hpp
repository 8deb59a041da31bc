// Synthetic contours for the align tests: an open, garment-like silhouette hanging between two
// grippers, resampled uniformly in arc length as vision delivers it.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

namespace unfurl::align::testing {

// Points of `curve(u)`, u ∈ [0, 1], resampled to `m` points equally spaced in arc length.
inline std::vector<Eigen::Vector2d> resample(const std::function<Eigen::Vector2d(double)>& curve,
                                             int m) {
  constexpr int kDense = 20000;
  std::vector<Eigen::Vector2d> dense(kDense + 1);
  std::vector<double> s(kDense + 1, 0.0);
  for (int k = 0; k <= kDense; ++k) {
    dense[k] = curve(double(k) / kDense);
    if (k > 0) s[k] = s[k - 1] + (dense[k] - dense[k - 1]).norm();
  }
  std::vector<Eigen::Vector2d> out(m);
  int k = 0;
  for (int i = 0; i < m; ++i) {
    const double target = m > 1 ? s[kDense] * i / (m - 1) : 0.0;
    while (k + 1 < kDense && s[k + 1] < target) ++k;
    const double span = s[k + 1] - s[k];
    const double t = span > 0 ? std::clamp((target - s[k]) / span, 0.0, 1.0) : 0.0;
    out[i] = dense[k] + t * (dense[k + 1] - dense[k]);
  }
  return out;
}

// An open silhouette hanging between two grippers at (∓half_width, 0), in pixels (y up): a
// superellipse half-outline down to (0, −depth) — `roundness` 1 is an ellipse, towards 0 a
// rectangle with sharp corners — bent by warp·sin(3πu) vertically and 0.5·warp·sin(2πu)
// sideways, which keeps the grippers fixed.
struct Outline {
  double half_width_px = 150;
  double depth_px = 400;
  double roundness = 0.4;
};

inline Eigen::Vector2d outline_point(const Outline& o, double u, double warp_px = 0) {
  const double t = M_PI * (1 + u);
  const double c = std::cos(t), s = std::sin(t);
  const double x = o.half_width_px * std::copysign(std::pow(std::abs(c), o.roundness), c);
  const double y = o.depth_px * std::copysign(std::pow(std::abs(s), o.roundness), s);
  return {x + 0.5 * warp_px * std::sin(2 * M_PI * u), y + warp_px * std::sin(3 * M_PI * u)};
}

inline std::vector<Eigen::Vector2d> outline_contour(const Outline& o, int m, double warp_px = 0) {
  return resample([&](double u) { return outline_point(o, u, warp_px); }, m);
}

// The default outline: a towel 300 px wide hanging 400 px.
inline std::vector<Eigen::Vector2d> towel_contour(int m, double warp_px = 0) {
  return outline_contour(Outline{}, m, warp_px);
}

// Seeded Gaussian pixel jitter on every point but the two grippers.
inline std::vector<Eigen::Vector2d> jittered(std::vector<Eigen::Vector2d> contour, double sigma_px,
                                             unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_px);
  for (size_t i = 1; i + 1 < contour.size(); ++i)
    contour[i] += Eigen::Vector2d(noise(rng), noise(rng));
  return contour;
}

}  // namespace unfurl::align::testing
