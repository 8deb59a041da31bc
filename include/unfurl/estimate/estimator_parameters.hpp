// The parameters of the HMM's models (§IV). The defaults are placeholders until the fitting tool
// (issue #4 §3: maximum likelihood on the training garments, written to
// firmware-config/estimator.yaml) replaces them; nothing here is a measured value.
#pragma once

#include "unfurl/align/contour_features.hpp"

namespace unfurl::estimate {

struct EstimatorParameters {
  // §IV-A softmax sharpness λ, per metre of depth: a vertex hanging 2.5 cm above the lowest one
  // is e^(−1) as likely to be grasped as the lowest. Placeholder.
  double lambda_per_m = 40.0;
  // §IV-B: observed height ~ N(h_sim + μ, σ_h²). Placeholders: no bias, 3 cm spread (the world's
  // measurement noise is ±1.5 cm per garment measurement, the height reading ~1 cm).
  double mu_m = 0.0;
  double sigma_h_m = 0.03;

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
