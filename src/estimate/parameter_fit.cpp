#include "unfurl/estimate/parameter_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "unfurl/core/strings.hpp"

namespace unfurl::estimate {

namespace {

double transition_log_likelihood(std::span<const LabelledTransition> samples,
                                 std::span<const CandidateArticle> candidates, double lambda) {
  double total = 0;
  for (const auto& s : samples) {
    const auto& hanging = candidates[s.article].hanging;
    const int n = hanging.vertex_count;
    double deepest = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      if (s.held_kept && j == s.held) continue;
      deepest = std::max(deepest, double(hanging.depth(s.held, j)));
    }
    double sum = 0;
    for (int j = 0; j < n; ++j) {
      if (s.held_kept && j == s.held) continue;
      sum += std::exp(lambda * (double(hanging.depth(s.held, j)) - deepest));
    }
    total += lambda * (double(hanging.depth(s.held, s.grasped)) - deepest) - std::log(sum);
  }
  return total;
}

}  // namespace

LambdaFit fit_lambda(std::span<const LabelledTransition> samples,
                     std::span<const CandidateArticle> candidates) {
  for (const auto& s : samples) {
    if (s.article < 0 || s.article >= int(candidates.size()) || s.held < 0 ||
        s.held >= candidates[s.article].vertex_count() || s.grasped < 0 ||
        s.grasped >= candidates[s.article].vertex_count() || (s.held_kept && s.held == s.grasped)) {
      throw std::invalid_argument(cat("fit_lambda: bad sample (article ", s.article, ", held ",
                                      s.held, ", grasped ", s.grasped, ")"));
    }
  }
  LambdaFit fit;
  fit.samples = samples.size();
  // Golden section on log λ.
  double lo = std::log(1.0), hi = std::log(5000.0);
  const double ratio = (std::sqrt(5.0) - 1) / 2;
  const auto value = [&](double log_lambda) {
    return transition_log_likelihood(samples, candidates, std::exp(log_lambda));
  };
  double a = hi - ratio * (hi - lo), b = lo + ratio * (hi - lo);
  double fa = value(a), fb = value(b);
  for (int iteration = 0; iteration < 60 && hi - lo > 1e-4; ++iteration) {
    if (fa < fb) {
      lo = a, a = b, fa = fb;
      b = lo + ratio * (hi - lo);
      fb = value(b);
    } else {
      hi = b, b = a, fb = fa;
      a = hi - ratio * (hi - lo);
      fa = value(a);
    }
  }
  fit.lambda_per_m = std::exp((lo + hi) / 2);
  fit.log_likelihood = value((lo + hi) / 2);
  return fit;
}

GaussianFit fit_gaussian(std::span<const double> residuals, double min_sigma) {
  GaussianFit fit;
  fit.samples = residuals.size();
  if (residuals.empty()) throw std::invalid_argument("fit_gaussian: no samples");
  for (double r : residuals) fit.mean += r;
  fit.mean /= double(residuals.size());
  double variance = 0;
  for (double r : residuals) variance += (r - fit.mean) * (r - fit.mean);
  fit.sigma = std::max(min_sigma, std::sqrt(variance / double(residuals.size())));
  return fit;
}

ContourDensityFit fit_contour_density(std::span<const double> true_state_costs) {
  std::vector<double> costs(true_state_costs.begin(), true_state_costs.end());
  std::sort(costs.begin(), costs.end());
  if (costs.size() < 2 || costs.front() == costs.back() || costs.front() < 0 ||
      !std::isfinite(costs.back())) {
    throw std::invalid_argument(
        "fit_contour_density: needs ≥ 2 finite, non-negative, unequal costs");
  }
  const double n = double(costs.size());
  ContourDensityFit best;
  best.samples = costs.size();
  best.log_likelihood = -std::numeric_limits<double>::infinity();
  std::vector<double> candidates_f{0.0};
  candidates_f.insert(candidates_f.end(), costs.begin(), costs.end() - 1);
  for (double f : candidates_f) {
    double excess = 0;
    for (double c : costs) excess += std::max(0.0, c - f);
    if (!(excess > 0)) continue;
    const double d =
        f > 0 ? (-excess + std::sqrt(excess * excess + 4 * excess * f * n)) / (2 * excess * f)
              : n / excess;
    const double log_likelihood = -n * std::log(f + 1 / d) - d * excess;
    if (log_likelihood > best.log_likelihood) {
      best.uniform_cost = f;
      best.decay_per_cost = d;
      best.log_likelihood = log_likelihood;
    }
  }
  return best;
}

}  // namespace unfurl::estimate
