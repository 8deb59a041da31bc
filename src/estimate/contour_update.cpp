#include "unfurl/estimate/contour_update.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "unfurl/align/contour_features.hpp"
#include "unfurl/align/dtw.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/estimate/contour_likelihood.hpp"
#include "unfurl/vision/silhouette.hpp"

namespace unfurl::estimate {

namespace {

constexpr double kNoMass = -std::numeric_limits<double>::infinity();

void check_two_gripper_belief(const Belief& belief, std::span<const CandidateArticle> candidates) {
  if (belief.phase() != GraspPhase::two_grippers) {
    throw std::invalid_argument("score_contour_states: the belief is not in the two-gripper phase");
  }
  if (belief.article_count() != int(candidates.size())) {
    throw std::invalid_argument(cat("score_contour_states: belief over ", belief.article_count(),
                                    " articles, ", candidates.size(), " candidates"));
  }
  for (const auto& candidate : candidates) {
    if (!candidate.model) {
      throw std::invalid_argument(
          cat("score_contour_states: candidate ", candidate.id, " has no model"));
    }
  }
}

}  // namespace

double TwoGripperView::separation_m() const {
  Eigen::Vector3d across = left_gripper_m - right_gripper_m;
  across.z() = 0;
  return across.norm();
}

Result<vision::ContourOptions> contour_options_for(const TwoGripperView& view,
                                                   const EstimatorParameters& parameters) {
  const auto left = view.camera.project(view.left_gripper_m);
  const auto right = view.camera.project(view.right_gripper_m);
  const auto where = [](const std::optional<Eigen::Vector2d>& px) {
    return px ? cat("at pixel (", px->x(), ", ", px->y(), ")") : std::string("behind the camera");
  };
  if (!left || !view.camera.in_image(*left)) {
    return Error{
        cat("two-gripper view: the left gripper is not in the camera's image (", where(left), ")")};
  }
  if (!right || !view.camera.in_image(*right)) {
    return Error{cat("two-gripper view: the right gripper is not in the camera's image (",
                     where(right), ")")};
  }
  vision::ContourOptions options;
  options.points = parameters.contour_points;
  options.start_px = *left;
  options.end_px = *right;
  return options;
}

Result<vision::Contour> predict_state_contour(const CandidateArticle& article,
                                              const GraspState& state,
                                              const PairSimulation& simulation,
                                              const TwoGripperView& view,
                                              const vision::ContourOptions& options) {
  const Eigen::Matrix3Xd placed =
      place_pair_configuration(simulation, state.first_vertex, state.second_vertex,
                               view.left_gripper_m, view.right_gripper_m);
  return vision::predict_contour(view.camera, placed, article.model->triangles(), options,
                                 view.exclude);
}

Result<ScoredStates> score_contour_states(
    const Belief& belief, std::span<const CandidateArticle> candidates, const TwoGripperView& view,
    const EstimatorParameters& parameters, PairSimulationCache& cache, ThreadPool& pool,
    const sim::SolverFactory& make_solver, const ContourProgress& progress) {
  const auto started = std::chrono::steady_clock::now();
  // Throttled progress from the workers: at most every 0.5 s, and once at the end.
  std::atomic<size_t> done{0};
  size_t total = 0;
  std::mutex progress_mutex;
  auto last_report = started;
  const auto tick = [&] {
    const size_t now_done = ++done;
    if (!progress) return;
    std::unique_lock lock(progress_mutex, std::try_to_lock);
    if (!lock) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_report < std::chrono::milliseconds(500)) return;
    last_report = now;
    progress(now_done, total);
  };
  check_two_gripper_belief(belief, candidates);
  ScoredStates scored_states;
  ContourUpdateStats& stats = scored_states.stats;
  stats.separation_m = view.separation_m();
  if (!(stats.separation_m >= 0.01)) {
    return Error{cat("two-gripper view: the grippers are ", stats.separation_m,
                     " m apart horizontally (at least 0.01 m needed)")};
  }
  if (int(view.observed_px.size()) != parameters.contour_points) {
    return Error{cat("two-gripper view: observed contour has ", view.observed_px.size(),
                     " points, the estimator uses ", parameters.contour_points)};
  }
  auto options = contour_options_for(view, parameters);
  if (!options) return options.error();
  const int bucket = cache.bucket_of(stats.separation_m);
  stats.simulated_separation_m = cache.separation_of(bucket);

  struct Job {
    int article = 0, state = 0;
    std::shared_ptr<const PairSimulation> simulation;
  };
  std::vector<Job> jobs;
  std::vector<std::vector<std::pair<int, int>>> pairs_of(size_t(belief.article_count()));
  for (int a = 0; a < belief.article_count(); ++a) {
    std::vector<std::pair<int, int>>& pairs = pairs_of[size_t(a)];
    for (int s = 0; s < belief.state_count(a); ++s) {
      if (belief.log_probability(a, s) == kNoMass) continue;
      const GraspState g = belief.grasp_state(a, s);
      pairs.emplace_back(std::min(g.first_vertex, g.second_vertex),
                         std::max(g.first_vertex, g.second_vertex));
      jobs.push_back({a, s, nullptr});
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    stats.pairs += pairs.size();
  }
  // The total counts every pair, cached or not: an estimate that only errs towards done.
  total = stats.pairs + jobs.size();
  for (int a = 0; a < belief.article_count(); ++a) {
    const size_t before = done;
    stats.simulated +=
        cache.fill(pool, candidates[a], pairs_of[size_t(a)], bucket, make_solver, tick);
    done = before + pairs_of[size_t(a)].size();
  }
  for (auto& job : jobs) {
    const GraspState g = belief.grasp_state(job.article, job.state);
    job.simulation = cache.find(candidates[job.article], g.first_vertex, g.second_vertex, bucket);
  }
  stats.states = jobs.size();

  const align::ContourFeatures observed =
      align::compute_features(view.observed_px, parameters.feature_weights);
  align::DtwOptions dtw_options;
  dtw_options.band = parameters.dtw_band;
  std::vector<double> costs(jobs.size(), std::numeric_limits<double>::infinity());
  std::vector<ContourOutcome> outcomes(jobs.size(), ContourOutcome::scored);
  std::vector<align::DtwWorkspace> workspaces(pool.size());
  pool.parallel_for(jobs.size(), [&](size_t k, size_t worker) {
    const Job& job = jobs[k];
    const PairSimulation& simulation = *job.simulation;
    if (simulation.status == sim::SolveStatus::infeasible) {
      outcomes[k] = ContourOutcome::infeasible;
      return;
    }
    if (simulation.status != sim::SolveStatus::optimal) {
      outcomes[k] = ContourOutcome::solver_failure;
      return;
    }
    const auto predicted =
        predict_state_contour(candidates[job.article], belief.grasp_state(job.article, job.state),
                              simulation, view, *options);
    if (!predicted) {
      outcomes[k] = ContourOutcome::contour_failure;
      return;
    }
    const auto features = align::compute_features(*predicted, parameters.feature_weights);
    costs[k] = align::dtw_cost(features, observed, dtw_options, &workspaces[worker]);
    tick();
  });
  if (progress) progress(total, total);

  double worst_scored = -1, best_scored = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < jobs.size(); ++k) {
    switch (outcomes[k]) {
      case ContourOutcome::scored:
        worst_scored = std::max(worst_scored, costs[k]);
        best_scored = std::min(best_scored, costs[k]);
        break;
      case ContourOutcome::infeasible:
        ++stats.infeasible;
        break;
      case ContourOutcome::solver_failure:
        ++stats.solver_failures;
        break;
      case ContourOutcome::contour_failure:
        ++stats.contour_failures;
        break;
    }
  }
  if (worst_scored < 0) {
    return Error{cat("contour update: none of the ", jobs.size(),
                     " live grasp states could be scored (", stats.infeasible, " infeasible at ",
                     stats.simulated_separation_m, " m, ", stats.solver_failures,
                     " solver failures, ", stats.contour_failures, " contour failures)")};
  }
  stats.best_cost = best_scored;
  scored_states.states.reserve(jobs.size());
  for (size_t k = 0; k < jobs.size(); ++k) {
    scored_states.states.push_back({jobs[k].article, jobs[k].state, costs[k], outcomes[k]});
  }
  scored_states.worst_cost = worst_scored;
  stats.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return scored_states;
}

Result<ContourUpdateStats> apply_contour_observation(
    Belief& belief, std::span<const CandidateArticle> candidates, const TwoGripperView& view,
    const EstimatorParameters& parameters, PairSimulationCache& cache, ThreadPool& pool,
    const sim::SolverFactory& make_solver, const ContourProgress& progress) {
  const auto started = std::chrono::steady_clock::now();
  auto scored = score_contour_states(belief, candidates, view, parameters, cache, pool, make_solver,
                                     progress);
  if (!scored) return scored.error();
  const double no_evidence = contour_log_likelihood(scored->worst_cost, parameters);
  Belief updated = belief;
  for (const ScoredState& state : scored->states) {
    double& log_p = updated.log_probabilities(state.article)[state.state];
    switch (state.outcome) {
      case ContourOutcome::scored:
        log_p += contour_log_likelihood(state.cost, parameters);
        break;
      case ContourOutcome::infeasible:
        log_p = kNoMass;
        break;
      case ContourOutcome::solver_failure:
      case ContourOutcome::contour_failure:
        log_p += no_evidence;
        break;
    }
  }
  if (auto normalised = updated.normalise(); !normalised) {
    return Error{cat("contour update: ", normalised.error().message)};
  }
  belief = std::move(updated);
  ContourUpdateStats stats = scored->stats;
  stats.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return stats;
}

}  // namespace unfurl::estimate
