// Maximum-likelihood fits of the §IV model parameters from labelled observations (issue #4 §3):
// the labels come from the world's ground truth on training garments (eval/training_labels.hpp);
// the fits here know only the model's densities.
#pragma once

#include <limits>
#include <span>
#include <vector>

#include "unfurl/estimate/candidate.hpp"
#include "unfurl/estimate/estimator_parameters.hpp"
#include "unfurl/vision/contour.hpp"

namespace unfurl::estimate {

struct LabelledTransition {
  int article = 0;
  int held = 0;            // vertex held before (alone)
  int grasped = 0;         // the vertex the free gripper took as the lowest point
  bool held_kept = false;  // the second grasp: `held` stays held, so it cannot be grasped (T')
  // The height the hold read before the grasp (applied to the belief); NaN where none was.
  double hold_height_m = std::numeric_limits<double>::quiet_NaN();
  // The holding gripper's height above the floor then (HangingHold::floor_below_m); +∞: no floor.
  double floor_below_m = std::numeric_limits<double>::infinity();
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

// Beyond §IV-A, the folded hang (EstimatorParameters::fold_shortfall_m): argmax over (λ, ε_t,
// fold shortfall, fold softness) of Σ log T(held → grasped), T the rows the estimator uses
// (lowest_point_row, second_grasp_row) with each sample's hold height, μ and σ_h from
// `height_model` (fit the heights first). The shortfall and softness are searched on a grid
// (shortfall 0 to 0.4 m by 2 cm, softness 1, 2, 4 and 8 cm), (λ, ε_t) as fit_lambda does for each;
// `without_fold` is fit_lambda's answer (the fold part off), which the grid's best must beat to be
// chosen (shortfall +∞ otherwise).
struct FoldFit {
  LambdaFit lambda;
  double shortfall_m = std::numeric_limits<double>::infinity();
  double softness_m = 0.03;
  LambdaFit without_fold;
};
FoldFit fit_lambda_with_fold(std::span<const LabelledTransition> samples,
                             std::span<const CandidateArticle> candidates,
                             const EstimatorParameters& height_model);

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
// Gaussians share the mean) by expectation-maximisation, the best of six starts from
// fit_gaussian_with_outliers' answer (core σ at 1, 1/2 and 1/4 of its σ, w = 1/3 or 2/3, s = 4σ);
// σ floored at `min_sigma`, s at 2σ (so the two do not swap or merge). Needs ≥ 3 residuals
// (std::invalid_argument otherwise).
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

// One labelled two-gripper view as a decision (unfurl-fit's contour fit): every live state's log
// probability just before the view, its DTW cost (an unscored state — no usable simulation or
// contour — carries the view's worst cost, as apply_contour_observation gives it; impossible
// states are left out), and whether it is a right answer (the true article, both grasp points
// within 5 cm of those held).
struct LabelledView {
  std::vector<double> log_prior;
  std::vector<double> cost;
  std::vector<char> correct;
  // For the feature-weight fit (feature_weight_fit.hpp), optional: the observed contour, and the
  // predicted contours of the states `kept` (indices into the lists above; an empty contour is an
  // unscored state). The states not kept carry little of the prior mass and are lumped there.
  vision::Contour observed_px;
  std::vector<int> kept;
  std::vector<vision::Contour> kept_predicted_px;
};

struct DecisionContourFit {
  double uniform_cost = 0;    // f
  double decay_per_cost = 0;  // d
  // Σ over the views of log P(a right state | the view), the contour update applied to the prior.
  double log_likelihood = 0;
  double start_log_likelihood = 0;  // the same at the (f, d) the search started from
  size_t views = 0;                 // views with at least one right state (the others are left out)
  size_t right_decisions = 0;  // views whose likeliest state afterwards is right (a tie is not)
  size_t start_right_decisions = 0;
};

// f and d by maximum conditional likelihood: the contour density that best tells the right
// states from the rest after the view, given what the estimator already believed.
// fit_contour_density sees the true states' costs alone, so it cannot tell whether a wrong state's
// lower cost is likely; here every competitor's cost counts. The density's normaliser cancels in
// the posterior, so only its shape matters: flat below f, decaying e^(−d (c − f)) above. Searched
// on a grid (f at 0 and the right states' cost deciles, d from 1e-5 to 1e-1, four per decade) and
// refined by coordinate steps, from `start` (reported beside). Needs a view with a right state and
// a wrong one (std::invalid_argument otherwise).
DecisionContourFit fit_contour_density_for_decisions(std::span<const LabelledView> views,
                                                     double start_uniform_cost,
                                                     double start_decay_per_cost);

}  // namespace unfurl::estimate
