#include "unfurl/estimate/height_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "check_candidates.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::estimate {

double height_log_likelihood(double observed_height_m, double simulated_height_m,
                             const EstimatorParameters& parameters) {
  const double sigma = parameters.sigma_h_m;
  const double z = (observed_height_m - simulated_height_m - parameters.mu_m) / sigma;
  const double gaussian = -0.5 * z * z - std::log(sigma) - 0.5 * std::log(2 * std::numbers::pi);
  const double outlier = parameters.height_outlier_fraction;
  if (outlier == 0) return gaussian;
  const double uniform = std::log(outlier / parameters.height_outlier_range_m);
  const double core = std::log1p(-outlier) + gaussian;
  // log(e^core + e^uniform) without overflow or underflow for any z.
  const double top = std::max(core, uniform);
  return top + std::log(std::exp(core - top) + std::exp(uniform - top));
}

Status apply_height_observation(Belief& belief, std::span<const CandidateArticle> candidates,
                                double observed_height_m, const EstimatorParameters& parameters) {
  detail::check_one_gripper_belief(belief, candidates, "apply_height_observation");
  if (!std::isfinite(observed_height_m) || observed_height_m <= 0) {
    return Error{
        cat("height observation: must be finite and positive, got ", observed_height_m, " m")};
  }
  if (!std::isfinite(parameters.sigma_h_m) || parameters.sigma_h_m <= 0 ||
      !std::isfinite(parameters.mu_m)) {
    return Error{cat("estimator parameters: sigma_h_m must be positive and mu_m finite, got ",
                     parameters.sigma_h_m, " and ", parameters.mu_m)};
  }
  if (!(parameters.height_outlier_fraction >= 0 && parameters.height_outlier_fraction < 1) ||
      !(parameters.height_outlier_range_m > 0) ||
      !std::isfinite(parameters.height_outlier_range_m)) {
    return Error{
        cat("estimator parameters: height outlier fraction must be in [0, 1) and its "
            "range positive, got ",
            parameters.height_outlier_fraction, " and ", parameters.height_outlier_range_m, " m")};
  }
  for (int a = 0; a < belief.article_count(); ++a) {
    std::span<double> log_p = belief.log_probabilities(a);
    for (size_t i = 0; i < log_p.size(); ++i) {
      log_p[i] +=
          height_log_likelihood(observed_height_m, candidates[a].hanging.height_m[i], parameters);
    }
  }
  // Every likelihood is finite, so states with mass keep it and normalisation cannot fail.
  return belief.normalise();
}

}  // namespace unfurl::estimate
