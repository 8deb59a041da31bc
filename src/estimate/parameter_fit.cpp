#include "unfurl/estimate/parameter_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>
#include <vector>

#include "unfurl/core/strings.hpp"
#include "unfurl/estimate/transition.hpp"

namespace unfurl::estimate {

namespace {

// log softmax(λ·d_held,·)_grasped per sample, over the vertices the gripper may take.
std::vector<double> softmax_log_probabilities(std::span<const LabelledTransition> samples,
                                              std::span<const CandidateArticle> candidates,
                                              double lambda) {
  std::vector<double> out;
  out.reserve(samples.size());
  for (const auto& s : samples) {
    const auto& hanging = candidates[s.article].hanging;
    const int n = hanging.vertex_count;
    double deepest = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < n; ++j) {
      if (s.held_kept && j == s.held) continue;
      deepest = std::max(deepest, floor_clamped_depth_m(hanging, s.held, j, s.floor_below_m));
    }
    double sum = 0;
    for (int j = 0; j < n; ++j) {
      if (s.held_kept && j == s.held) continue;
      sum +=
          std::exp(lambda * (floor_clamped_depth_m(hanging, s.held, j, s.floor_below_m) - deepest));
    }
    out.push_back(
        lambda * (floor_clamped_depth_m(hanging, s.held, s.grasped, s.floor_below_m) - deepest) -
        std::log(sum));
  }
  return out;
}

// Σ log((1 − ε) q_s + ε / N'_s) for the softmax probabilities q_s = e^log_q[s].
double mixture_log_likelihood(std::span<const double> log_q, std::span<const double> uniform,
                              double outlier) {
  double total = 0;
  for (size_t k = 0; k < log_q.size(); ++k) {
    total += outlier == 0 ? log_q[k]
                          : std::log((1 - outlier) * std::exp(log_q[k]) + outlier * uniform[k]);
  }
  return total;
}

// argmax of a unimodal f on [lo, hi] by golden section; returns (x, f(x)).
template <typename F>
std::pair<double, double> golden_maximum(F&& f, double lo, double hi, double tolerance) {
  const double ratio = (std::sqrt(5.0) - 1) / 2;
  double a = hi - ratio * (hi - lo), b = lo + ratio * (hi - lo);
  double fa = f(a), fb = f(b);
  for (int iteration = 0; iteration < 80 && hi - lo > tolerance; ++iteration) {
    if (fa < fb) {
      lo = a, a = b, fa = fb;
      b = lo + ratio * (hi - lo);
      fb = f(b);
    } else {
      hi = b, b = a, fb = fa;
      a = hi - ratio * (hi - lo);
      fa = f(a);
    }
  }
  const double x = (lo + hi) / 2;
  return {x, f(x)};
}

double normal_log_density(double x, double mean, double sigma) {
  const double z = (x - mean) / sigma;
  return -0.5 * z * z - std::log(sigma) - 0.5 * std::log(2 * std::numbers::pi);
}

}  // namespace

namespace {

void check_transitions(std::span<const LabelledTransition> samples,
                       std::span<const CandidateArticle> candidates, const char* caller) {
  for (const auto& s : samples) {
    if (s.article < 0 || s.article >= int(candidates.size()) || s.held < 0 ||
        s.held >= candidates[s.article].vertex_count() || s.grasped < 0 ||
        s.grasped >= candidates[s.article].vertex_count() || (s.held_kept && s.held == s.grasped)) {
      throw std::invalid_argument(cat(caller, ": bad sample (article ", s.article, ", held ",
                                      s.held, ", grasped ", s.grasped, ")"));
    }
  }
}

// 1/N' per sample, N' the vertices the gripper may take.
std::vector<double> uniform_probabilities(std::span<const LabelledTransition> samples,
                                          std::span<const CandidateArticle> candidates) {
  std::vector<double> uniform;
  for (const auto& s : samples) {
    uniform.push_back(1.0 / double(candidates[s.article].vertex_count() - (s.held_kept ? 1 : 0)));
  }
  return uniform;
}

// fit_lambda's search over (λ, ε_t) for the per-sample log-probabilities without the outlier part
// that `log_q_of(λ)` returns.
template <typename LogQ>
LambdaFit fit_lambda_profile(size_t samples, std::span<const double> uniform,
                             bool fit_outlier_fraction, LogQ log_q_of) {
  LambdaFit fit;
  fit.samples = samples;
  // The best ε_t for one λ, and the log-likelihood there.
  const auto profile = [&](double log_lambda) {
    const auto log_q = log_q_of(std::exp(log_lambda));
    if (!fit_outlier_fraction) return std::pair{0.0, mixture_log_likelihood(log_q, uniform, 0)};
    return golden_maximum(
        [&](double outlier) { return mixture_log_likelihood(log_q, uniform, outlier); }, 0.0, 0.5,
        1e-6);
  };
  double lo = std::log(1.0), hi = std::log(5000.0);
  if (fit_outlier_fraction) {
    // The profile need not be concave in λ: bracket its best on a grid first.
    constexpr int kGrid = 40;
    const double step = (hi - lo) / kGrid;
    int best = 0;
    double best_value = -std::numeric_limits<double>::infinity();
    for (int k = 0; k <= kGrid; ++k) {
      const double value = profile(lo + k * step).second;
      if (value > best_value) best = k, best_value = value;
    }
    const double centre = lo + best * step;
    lo = std::max(lo, centre - step), hi = std::min(hi, centre + step);
  }
  const auto [log_lambda, log_likelihood] =
      golden_maximum([&](double x) { return profile(x).second; }, lo, hi, 1e-4);
  fit.lambda_per_m = std::exp(log_lambda);
  fit.outlier_fraction = profile(log_lambda).first;
  fit.log_likelihood = log_likelihood;
  return fit;
}

}  // namespace

LambdaFit fit_lambda(std::span<const LabelledTransition> samples,
                     std::span<const CandidateArticle> candidates, bool fit_outlier_fraction) {
  check_transitions(samples, candidates, "fit_lambda");
  const auto uniform = uniform_probabilities(samples, candidates);
  return fit_lambda_profile(samples.size(), uniform, fit_outlier_fraction, [&](double lambda) {
    return softmax_log_probabilities(samples, candidates, lambda);
  });
}

FoldFit fit_lambda_with_fold(std::span<const LabelledTransition> samples,
                             std::span<const CandidateArticle> candidates,
                             const EstimatorParameters& height_model) {
  check_transitions(samples, candidates, "fit_lambda_with_fold");
  FoldFit best;
  best.without_fold = best.lambda = fit_lambda(samples, candidates, true);
  const auto uniform = uniform_probabilities(samples, candidates);
  // Per sample, the fold row's probabilities of the vertex grasped and of the one held (the
  // second grasp renormalises without it, as second_grasp_row does); φ per grid point.
  std::vector<double> fold_grasped(samples.size(), 0.0), fold_held(samples.size(), 0.0);
  for (size_t k = 0; k < samples.size(); ++k) {
    const auto& s = samples[k];
    if (!std::isfinite(s.hold_height_m)) continue;
    const auto row = fold_row(candidates[s.article].hanging, s.held, s.hold_height_m, height_model,
                              s.floor_below_m);
    fold_grasped[k] = row[size_t(s.grasped)];
    fold_held[k] = row[size_t(s.held)];
  }
  std::vector<double> phi(samples.size());
  std::vector<double> row;
  for (int shortfall_cm = 0; shortfall_cm <= 40; shortfall_cm += 2) {
    for (const double softness_m : {0.01, 0.02, 0.04, 0.08}) {
      EstimatorParameters p = height_model;
      p.fold_shortfall_m = shortfall_cm / 100.0;
      p.fold_softness_m = softness_m;
      for (size_t k = 0; k < samples.size(); ++k) {
        const auto& s = samples[k];
        phi[k] = std::isfinite(s.hold_height_m)
                     ? fold_probability(floor_clamped_height_m(candidates[s.article].hanging,
                                                               s.held, s.floor_below_m),
                                        s.hold_height_m, p)
                     : 0.0;
      }
      const auto log_q_of = [&](double lambda) {
        std::vector<double> out;
        out.reserve(samples.size());
        for (size_t k = 0; k < samples.size(); ++k) {
          const auto& s = samples[k];
          const auto& hanging = candidates[s.article].hanging;
          const auto clamped = [&](int j) {
            return floor_clamped_depth_m(hanging, s.held, j, s.floor_below_m);
          };
          const double deepest = floor_clamped_height_m(hanging, s.held, s.floor_below_m);
          double sum = 0;
          for (int j = 0; j < hanging.vertex_count; ++j) {
            sum += std::exp(lambda * (clamped(j) - deepest));
          }
          const auto softmax = [&](int j) {
            return std::exp(lambda * (clamped(j) - deepest)) / sum;
          };
          double q = (1 - phi[k]) * softmax(s.grasped) + phi[k] * fold_grasped[k];
          if (s.held_kept) q /= 1 - ((1 - phi[k]) * softmax(s.held) + phi[k] * fold_held[k]);
          out.push_back(std::log(q));
        }
        return out;
      };
      const LambdaFit fit = fit_lambda_profile(samples.size(), uniform, true, log_q_of);
      if (fit.log_likelihood > best.lambda.log_likelihood) {
        best.lambda = fit;
        best.shortfall_m = p.fold_shortfall_m;
        best.softness_m = softness_m;
      }
    }
  }
  return best;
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
  for (double r : residuals) fit.log_likelihood += normal_log_density(r, fit.mean, fit.sigma);
  return fit;
}

GaussianFit fit_gaussian_with_outliers(std::span<const double> residuals, double min_sigma,
                                       double range_m) {
  if (residuals.size() < 2) throw std::invalid_argument("fit_gaussian_with_outliers: < 2 samples");
  if (!(range_m > 0)) throw std::invalid_argument("fit_gaussian_with_outliers: range must be > 0");
  std::vector<double> sorted(residuals.begin(), residuals.end());
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::vector<double> deviation;
  for (double r : sorted) deviation.push_back(std::abs(r - median));
  std::sort(deviation.begin(), deviation.end());
  GaussianFit fit;
  fit.samples = residuals.size();
  fit.mean = median;
  fit.sigma = std::max(min_sigma, 1.4826 * deviation[deviation.size() / 2]);
  fit.outlier_fraction = 0.1;
  const double log_uniform = -std::log(range_m);
  std::vector<double> core(residuals.size());
  double previous = -std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < 1000; ++iteration) {
    // E step: the responsibility of the Gaussian for each residual, and the log-likelihood.
    double log_likelihood = 0;
    for (size_t k = 0; k < residuals.size(); ++k) {
      const double g =
          std::log1p(-fit.outlier_fraction) + normal_log_density(residuals[k], fit.mean, fit.sigma);
      const double u = std::log(fit.outlier_fraction) + log_uniform;
      const double top = std::max(g, u);
      const double total = top + std::log(std::exp(g - top) + std::exp(u - top));
      core[k] = std::exp(g - total);
      log_likelihood += total;
    }
    fit.log_likelihood = log_likelihood;
    if (log_likelihood - previous < 1e-10) break;
    previous = log_likelihood;
    // M step.
    double weight = 0, mean = 0, variance = 0;
    for (size_t k = 0; k < residuals.size(); ++k) weight += core[k], mean += core[k] * residuals[k];
    mean /= weight;
    for (size_t k = 0; k < residuals.size(); ++k) {
      variance += core[k] * (residuals[k] - mean) * (residuals[k] - mean);
    }
    fit.mean = mean;
    fit.sigma = std::max(min_sigma, std::sqrt(variance / weight));
    // Kept inside (0, 1): ε = 0 or 1 would stop EM there for good.
    fit.outlier_fraction = std::clamp(1 - weight / double(residuals.size()), 1e-9, 1 - 1e-9);
  }
  return fit;
}

namespace {

// EM for the three-part height mixture from `fit` (fit_height_mixture).
GaussianFit height_mixture_em(std::span<const double> residuals, GaussianFit fit, double min_sigma,
                              double range_m) {
  const double log_uniform = -std::log(range_m);
  const size_t n = residuals.size();
  std::vector<double> core(n), wide(n);
  double previous = -std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < 5000; ++iteration) {
    // E step: each part's responsibility for each residual, and the log-likelihood.
    double log_likelihood = 0;
    for (size_t k = 0; k < n; ++k) {
      const double c = std::log1p(-fit.outlier_fraction - fit.wide_fraction) +
                       normal_log_density(residuals[k], fit.mean, fit.sigma);
      const double w =
          std::log(fit.wide_fraction) + normal_log_density(residuals[k], fit.mean, fit.wide_sigma);
      const double u = std::log(fit.outlier_fraction) + log_uniform;
      const double top = std::max({c, w, u});
      const double total =
          top + std::log(std::exp(c - top) + std::exp(w - top) + std::exp(u - top));
      core[k] = std::exp(c - total);
      wide[k] = std::exp(w - total);
      log_likelihood += total;
    }
    fit.log_likelihood = log_likelihood;
    if (log_likelihood - previous < 1e-10) break;
    previous = log_likelihood;
    // M step. The shared mean weighs each residual by its responsibilities over the variances.
    double core_weight = 0, wide_weight = 0, mean_num = 0, mean_den = 0;
    for (size_t k = 0; k < n; ++k) {
      core_weight += core[k];
      wide_weight += wide[k];
      const double precision =
          core[k] / (fit.sigma * fit.sigma) + wide[k] / (fit.wide_sigma * fit.wide_sigma);
      mean_num += precision * residuals[k];
      mean_den += precision;
    }
    fit.mean = mean_num / mean_den;
    double core_var = 0, wide_var = 0;
    for (size_t k = 0; k < n; ++k) {
      const double d2 = (residuals[k] - fit.mean) * (residuals[k] - fit.mean);
      core_var += core[k] * d2;
      wide_var += wide[k] * d2;
    }
    fit.sigma = std::max(min_sigma, std::sqrt(core_var / core_weight));
    fit.wide_sigma = std::max(2 * fit.sigma, std::sqrt(wide_var / std::max(wide_weight, 1e-12)));
    // Kept inside (0, 1): a fraction of exactly 0 would stop EM there for good.
    fit.wide_fraction = std::clamp(wide_weight / double(n), 1e-9, 1 - 1e-6);
    fit.outlier_fraction = std::clamp(1 - (core_weight + wide_weight) / double(n), 1e-9, 1 - 1e-6);
    if (fit.wide_fraction + fit.outlier_fraction >= 1 - 1e-6) {
      fit.wide_fraction = (1 - 1e-6) - fit.outlier_fraction;
    }
  }
  return fit;
}

}  // namespace

GaussianFit fit_height_mixture(std::span<const double> residuals, double min_sigma,
                               double range_m) {
  if (residuals.size() < 3) throw std::invalid_argument("fit_height_mixture: < 3 samples");
  const GaussianFit single = fit_gaussian_with_outliers(residuals, min_sigma, range_m);
  // EM finds a local optimum: on 81 world heights one start (core σ, w 1/3) stopped at a wide core
  // 5 nats below a sharp core with a wide part. Several starts, the core from the one-Gaussian σ
  // down to a quarter of it, the wide part 4 core σ and a third or two thirds of the mass; the
  // best is kept.
  GaussianFit best;
  best.log_likelihood = -std::numeric_limits<double>::infinity();
  for (double core_scale : {1.0, 0.5, 0.25}) {
    for (double wide_fraction : {1.0 / 3, 2.0 / 3}) {
      GaussianFit start = single;
      start.sigma = std::max(min_sigma, core_scale * single.sigma);
      start.wide_sigma = 4 * start.sigma;
      start.wide_fraction = wide_fraction;
      start.outlier_fraction = std::clamp(single.outlier_fraction, 1e-9, 0.25);
      const GaussianFit fit = height_mixture_em(residuals, start, min_sigma, range_m);
      if (fit.log_likelihood > best.log_likelihood) best = fit;
    }
  }
  return best;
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

namespace {

struct DecisionScore {
  double log_likelihood = 0;
  size_t right_decisions = 0;
};

DecisionScore score_decisions(std::span<const LabelledView* const> views, double f, double d) {
  DecisionScore score;
  std::vector<double> log_posterior;
  for (const LabelledView* view_pointer : views) {
    const LabelledView& view = *view_pointer;
    log_posterior.resize(view.cost.size());
    double top = -std::numeric_limits<double>::infinity();
    // A tie between a right and a wrong state is not a right decision.
    double best_right = top, best_wrong = top;
    for (size_t k = 0; k < view.cost.size(); ++k) {
      log_posterior[k] = view.log_prior[k] - d * std::max(0.0, view.cost[k] - f);
      top = std::max(top, log_posterior[k]);
      double& best = view.correct[k] ? best_right : best_wrong;
      best = std::max(best, log_posterior[k]);
    }
    double all = 0, right = 0;
    for (size_t k = 0; k < view.cost.size(); ++k) {
      const double p = std::exp(log_posterior[k] - top);
      all += p;
      if (view.correct[k]) right += p;
    }
    score.log_likelihood += std::log(right) - std::log(all);
    if (best_right > best_wrong) ++score.right_decisions;
  }
  return score;
}

}  // namespace

DecisionContourFit fit_contour_density_for_decisions(std::span<const LabelledView> views,
                                                     double start_uniform_cost,
                                                     double start_decay_per_cost) {
  // Views without a right state say nothing about f and d (log 0 whatever they are).
  // Pointers, not copies: a world view has ~190 000 states.
  std::vector<const LabelledView*> usable;
  bool any_wrong = false;
  std::vector<double> right_costs;
  for (const LabelledView& view : views) {
    if (view.cost.size() != view.log_prior.size() || view.cost.size() != view.correct.size()) {
      throw std::invalid_argument(
          "fit_contour_density_for_decisions: a view's lists differ in size");
    }
    bool right = false;
    for (size_t k = 0; k < view.cost.size(); ++k) {
      if (!std::isfinite(view.cost[k]) || view.cost[k] < 0) {
        throw std::invalid_argument("fit_contour_density_for_decisions: costs must be finite, ≥ 0");
      }
      if (view.correct[k]) {
        right = true;
        right_costs.push_back(view.cost[k]);
      } else {
        any_wrong = true;
      }
    }
    if (right) usable.push_back(&view);
  }
  if (usable.empty() || !any_wrong) {
    throw std::invalid_argument(
        "fit_contour_density_for_decisions: needs a view with a right state, and a wrong state");
  }
  std::sort(right_costs.begin(), right_costs.end());
  std::vector<double> grid_f{0.0};
  for (int decile = 1; decile < 10; ++decile) {
    grid_f.push_back(right_costs[right_costs.size() * size_t(decile) / 10]);
  }
  DecisionContourFit fit;
  fit.views = usable.size();
  const DecisionScore start = score_decisions(usable, start_uniform_cost, start_decay_per_cost);
  fit.start_log_likelihood = start.log_likelihood;
  fit.start_right_decisions = start.right_decisions;
  fit.uniform_cost = start_uniform_cost;
  fit.decay_per_cost = start_decay_per_cost;
  fit.log_likelihood = start.log_likelihood;
  fit.right_decisions = start.right_decisions;
  const auto consider = [&](double f, double d) {
    if (f < 0 || !(d > 0)) return false;
    const DecisionScore score = score_decisions(usable, f, d);
    if (!(score.log_likelihood > fit.log_likelihood)) return false;
    fit.uniform_cost = f;
    fit.decay_per_cost = d;
    fit.log_likelihood = score.log_likelihood;
    fit.right_decisions = score.right_decisions;
    return true;
  };
  for (double f : grid_f) {
    for (int step = 0; step <= 16; ++step) consider(f, 1e-5 * std::pow(10.0, step / 4.0));
  }
  // Coordinate steps from the grid's best: f by a shrinking fraction of the costs' spread, d by a
  // shrinking factor.
  double f_step = 0.1 * (right_costs.back() - right_costs.front()), d_factor = std::pow(10.0, 0.25);
  for (int round = 0; round < 12; ++round) {
    const double f = fit.uniform_cost, d = fit.decay_per_cost;
    const bool moved = consider(f + f_step, d) || consider(f - f_step, d) ||
                       consider(f, d * d_factor) || consider(f, d / d_factor);
    if (!moved) {
      f_step /= 2;
      d_factor = std::sqrt(d_factor);
    }
  }
  return fit;
}

}  // namespace unfurl::estimate
