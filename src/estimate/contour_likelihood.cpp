#include "unfurl/estimate/contour_likelihood.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "unfurl/core/strings.hpp"

namespace unfurl::estimate {

double contour_log_likelihood(double dtw_cost, const EstimatorParameters& parameters) {
  const double f = parameters.contour_uniform_cost;
  const double d = parameters.contour_decay_per_cost;
  if (!(f >= 0) || !(d > 0) || !std::isfinite(f) || !std::isfinite(d)) {
    throw std::invalid_argument(cat("contour_log_likelihood: f = ", f, ", d = ", d));
  }
  if (std::isnan(dtw_cost) || dtw_cost < 0) {
    throw std::invalid_argument(cat("contour_log_likelihood: cost ", dtw_cost));
  }
  if (dtw_cost == std::numeric_limits<double>::infinity()) {
    return -std::numeric_limits<double>::infinity();
  }
  const double log_normaliser = -std::log(f + 1 / d);
  return dtw_cost < f ? log_normaliser : log_normaliser - d * (dtw_cost - f);
}

}  // namespace unfurl::estimate
