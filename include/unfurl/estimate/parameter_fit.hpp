// Maximum-likelihood fits of the §IV model parameters from labelled observations (issue #4 §3):
// the labels come from the world's ground truth on training garments (eval/training_labels.hpp);
// the fits here know only the model's densities.
#pragma once

#include <span>
#include <vector>

#include "unfurl/estimate/candidate.hpp"

namespace unfurl::estimate {

struct LabelledTransition {
  int article = 0;
  int held = 0;            // vertex held before (alone)
  int grasped = 0;         // the vertex the free gripper took as the lowest point
  bool held_kept = false;  // the second grasp: `held` stays held, so it cannot be grasped (T')
};

struct LambdaFit {
  double lambda_per_m = 0;
  double outlier_fraction = 0;  // ε_t (transition.hpp); 0 unless fitted
  double log_likelihood = 0;    // at the optimum, nats
  size_t samples = 0;
};

// argmax_λ Σ log softmax(λ·d_held,·)_grasped over λ in [1, 5000] per metre. The log-likelihood is
// concave in λ (a linear term minus a log-sum-exp), so a golden-section search finds the optimum.
// With `fit_outlier_fraction`, argmax over (λ, ε_t ∈ [0, 0.5]) of Σ log((1 − ε_t) softmax + ε_t /
// N'), N' the vertices the gripper may take: concave in ε_t for each λ (a golden section inside),
// the profile over λ searched on a grid and then refined by a golden section around its best.
LambdaFit fit_lambda(std::span<const LabelledTransition> samples,
                     std::span<const CandidateArticle> candidates,
                     bool fit_outlier_fraction = false);

struct GaussianFit {
  double mean = 0, sigma = 0;
  double outlier_fraction = 0;               // ε of the uniform part; 0 for fit_gaussian
  double wide_fraction = 0, wide_sigma = 0;  // the wide Gaussian (fit_height_mixture only)
  double log_likelihood = 0;                 // nats, at the fit
  size_t samples = 0;
};
// ML mean and standard deviation (the biased, ML one), σ floored at `min_sigma`.
GaussianFit fit_gaussian(std::span<const double> residuals, double min_sigma);
// ML (μ, σ, ε) of (1 − ε) N(μ, σ²) + ε / range_m (height_model.hpp) by expectation-maximisation
// from the median and the scaled median absolute deviation, σ floored at `min_sigma`. Needs ≥ 2
// residuals (std::invalid_argument otherwise).
GaussianFit fit_gaussian_with_outliers(std::span<const double> residuals, double min_sigma,
                                       double range_m);
// ML (μ, σ, w, s, ε) of (1 − ε − w) N(μ, σ²) + w N(μ, s²) + ε / range_m (height_model.hpp; the two
// Gaussians share the mean) by expectation-maximisation, started from fit_gaussian_with_outliers'
// answer with w = 1/3 and s = 4σ; σ floored at `min_sigma`, s at 2σ (so the two do not swap or
// merge). Needs ≥ 3 residuals (std::invalid_argument otherwise).
GaussianFit fit_height_mixture(std::span<const double> residuals, double min_sigma, double range_m);

struct ContourDensityFit {
  double uniform_cost = 0;    // f
  double decay_per_cost = 0;  // d
  double log_likelihood = 0;
  size_t samples = 0;
};
// ML f and d of the uniform-then-exponential density (contour_likelihood.hpp) for the DTW costs of
// the true states. For a given f the optimal d solves S·f·d² + S·d − n = 0 (S = Σ max(0, c − f));
// the likelihood is then searched over f among 0 and the sample values. Needs ≥ 2 samples not
// all equal (std::invalid_argument otherwise).
ContourDensityFit fit_contour_density(std::span<const double> true_state_costs);

}  // namespace unfurl::estimate
