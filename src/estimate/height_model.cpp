#include "unfurl/estimate/height_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "check_candidates.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::estimate {

namespace {

double normal_log_density(double x, double sigma) {
  const double z = x / sigma;
  return -0.5 * z * z - std::log(sigma) - 0.5 * std::log(2 * std::numbers::pi);
}

}  // namespace

double height_log_likelihood(double observed_height_m, double simulated_height_m,
                             const EstimatorParameters& parameters) {
  const double residual = observed_height_m - simulated_height_m - parameters.mu_m;
  const double outlier = parameters.height_outlier_fraction;
  const double wide = parameters.height_wide_fraction;
  const double gaussian = normal_log_density(residual, parameters.sigma_h_m);
  if (outlier == 0 && wide == 0) return gaussian;
  // log(Σ e^part) without overflow or underflow for any residual.
  const double parts[3] = {
      std::log1p(-outlier - wide) + gaussian,
      wide > 0 ? std::log(wide) + normal_log_density(residual, parameters.height_wide_sigma_m)
               : -std::numeric_limits<double>::infinity(),
      outlier > 0 ? std::log(outlier / parameters.height_outlier_range_m)
                  : -std::numeric_limits<double>::infinity()};
  const double top = std::max({parts[0], parts[1], parts[2]});
  double sum = 0;
  for (double part : parts) sum += std::exp(part - top);
  return top + std::log(sum);
}

Status apply_height_observation(Belief& belief, std::span<const CandidateArticle> candidates,
                                double observed_height_m, const EstimatorParameters& parameters,
                                double floor_below_m) {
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
  if (!(parameters.height_wide_fraction >= 0) ||
      !(parameters.height_wide_fraction + parameters.height_outlier_fraction < 1) ||
      !(parameters.height_wide_sigma_m > 0) || !std::isfinite(parameters.height_wide_sigma_m)) {
    return Error{
        cat("estimator parameters: the wide height part's fraction must be ≥ 0 and, with "
            "the outlier fraction, below 1, and its sigma positive, got ",
            parameters.height_wide_fraction, " and ", parameters.height_wide_sigma_m, " m")};
  }
  if (!(floor_below_m > 0)) {
    return Error{
        cat("height observation: the floor must be below the gripper, got ", floor_below_m, " m")};
  }
  for (int a = 0; a < belief.article_count(); ++a) {
    std::span<double> log_p = belief.log_probabilities(a);
    for (size_t i = 0; i < log_p.size(); ++i) {
      const double simulated_m = std::min(double(candidates[a].hanging.height_m[i]), floor_below_m);
      log_p[i] += height_log_likelihood(observed_height_m, simulated_m, parameters);
    }
  }
  // Every likelihood is finite, so states with mass keep it and normalisation cannot fail.
  return belief.normalise();
}

}  // namespace unfurl::estimate
