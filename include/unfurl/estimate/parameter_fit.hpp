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
  double log_likelihood = 0;  // at the optimum, nats
  size_t samples = 0;
};

// argmax_λ Σ log softmax(λ·d_held,·)_grasped over λ in [1, 5000] per metre. The log-likelihood is
// concave in λ (a linear term minus a log-sum-exp), so a golden-section search finds the optimum.
LambdaFit fit_lambda(std::span<const LabelledTransition> samples,
                     std::span<const CandidateArticle> candidates);

struct GaussianFit {
  double mean = 0, sigma = 0;
  size_t samples = 0;
};
// ML mean and standard deviation (the biased, ML one), σ floored at `min_sigma`.
GaussianFit fit_gaussian(std::span<const double> residuals, double min_sigma);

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
