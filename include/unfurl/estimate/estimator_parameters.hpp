// The parameters of the HMM's models (§IV). The defaults are placeholders until the fitting tool
// (issue #4 §3: maximum likelihood on the training garments, written to
// firmware-config/estimator.yaml) replaces them; nothing here is a measured value.
#pragma once

#include <limits>

#include "unfurl/align/contour_features.hpp"

namespace unfurl::estimate {

struct EstimatorParameters {
  // §IV-A softmax sharpness λ, per metre of depth: a vertex hanging 2.5 cm above the lowest one
  // is e^(−1) as likely to be grasped as the lowest. Placeholder.
  double lambda_per_m = 40.0;
  // Beyond §IV-A: with probability ε_t the free gripper takes a vertex whatever its depth
  // (uniformly among those it may take). In the world a garment that has not unfolded, or a fold
  // caught with the tip, put the vertex really taken up to 0.47 m above the simulated lowest one
  // (unfurl-fit --labels); with ε_t = 0 one such grasp flattens the fitted λ for every state.
  // 0 is the paper's model.
  double lowest_point_outlier_fraction = 0.0;
  // Beyond §IV-A: a garment that hangs well short of its simulated line is folded or caught on
  // itself, and its lowest point is then not the simulation's. In the world's training runs every
  // hold read 15 cm or more short took a vertex up to 0.63 m above the simulated lowest one, and
  // nearly every hold within a few cm took the lowest (unfurl-fit --labels, 2026-12-22). With the
  // hold's height h observed, state i hangs folded with probability
  //   φ_i = logistic((s_i − fold_shortfall_m) / fold_softness_m),  s_i = h_sim(i) + μ − h,
  // and then its lowest point is any vertex the simulation hangs at least h − μ below i (no
  // vertex hangs deeper than its strain-limited line, so the fold lifted it to h; softened by
  // σ_h). +∞: no fold part, the transition ignores heights (the paper's).
  double fold_shortfall_m = std::numeric_limits<double>::infinity();
  double fold_softness_m = 0.03;
  // §IV-B: observed height ~ N(h_sim + μ, σ_h²). Placeholders: no bias, 3 cm spread (the world's
  // measurement noise is ±1.5 cm per garment measurement, the height reading ~1 cm).
  double mu_m = 0.0;
  double sigma_h_m = 0.03;
  // Beyond §IV-B: with probability ε_h the height is any in [0, H] (uniform): the world's heights
  // have a Gaussian core of a few cm and a tail to 0.95 m short where the garment hung folded.
  // ε_h = 0 is the paper's model.
  double height_outlier_fraction = 0.0;
  double height_outlier_range_m = 2.0;  // H: longer than any hang below the grippers
  // Beyond §IV-B: with probability w_h the height is N(h_sim + μ, s_h²), a wide Gaussian beside
  // the core. Where unfurld hangs a garment the head looks down at it, and the reading of a long
  // hang errs by up to +0.4 m (the lowest pixel lies in front of the gripper's plane); a garment
  // that hung folded reads up to 0.8 m short (unfurl-fit --labels, 2026-12-22): a third of the
  // heights, too many for the uniform part, while the rest lie within a few cm. w_h = 0: the
  // core and the uniform part only.
  double height_wide_fraction = 0.0;
  double height_wide_sigma_m = 0.2;
  // A reading without the stereo tip (the single camera's alone, HeightReading) is not applied.
  // The model is fitted on the mean of both readings; where unfurld hangs a garment the single
  // camera alone reads +173 mm long on average (bench/height_bench), so such a reading takes a
  // garment for a longer one (the demo's t-shirt, 1.16 and 1.17 m, no longer than 0.9 m in the
  // model: the hand towel). false: every reading is applied (frames with the left eye only).
  bool height_requires_stereo = false;

  // §IV-C contour likelihood of a DTW cost c (DESIGN.md's normalised form): uniform below f,
  // exponential with rate d above it. Placeholders chosen from the costs the tests see with the
  // default weights at 100 points: a good match costs a few hundred, a wrong article thousands.
  double contour_uniform_cost = 400;     // f
  double contour_decay_per_cost = 0.01;  // d
  align::FeatureWeights feature_weights;
  int contour_points = 100;  // M, samples per contour (observed and predicted)
  int dtw_band = -1;         // Sakoe-Chiba half-width; < 0 the full matrix
};

}  // namespace unfurl::estimate
