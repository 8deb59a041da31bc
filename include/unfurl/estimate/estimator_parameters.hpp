// The parameters of the HMM's models (§IV). The defaults are placeholders until the fitting tool
// (issue #4 §3: maximum likelihood on the training garments, written to
// firmware-config/estimator.yaml) replaces them; nothing here is a measured value.
#pragma once

namespace unfurl::estimate {

struct EstimatorParameters {
  // §IV-A softmax sharpness λ, per metre of depth: a vertex hanging 2.5 cm above the lowest one
  // is e^(−1) as likely to be grasped as the lowest. Placeholder.
  double lambda_per_m = 40.0;
  // §IV-B: observed height ~ N(h_sim + μ, σ_h²). Placeholders: no bias, 3 cm spread (the world's
  // measurement noise is ±1.5 cm per garment measurement, the height reading ~1 cm).
  double mu_m = 0.0;
  double sigma_h_m = 0.03;
};

}  // namespace unfurl::estimate
