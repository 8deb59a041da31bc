#include "unfurl/eval/training_labels.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "unfurl/align/contour_features.hpp"
#include "unfurl/align/dtw.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/estimate/contour_update.hpp"
#include "unfurl/estimate/estimator.hpp"
#include "unfurl/estimate/feature_weight_fit.hpp"
#include "unfurl/estimate/transition.hpp"
#include "unfurl/eval/disambiguation.hpp"
#include "unfurl/eval/observation_file.hpp"

namespace unfurl::eval {

TrainingLabels label_sequence(const WorldSequence& sequence,
                              std::span<const estimate::CandidateArticle> candidates, int article,
                              const estimate::EstimatorParameters& parameters,
                              estimate::PairSimulationCache& cache, ThreadPool& pool,
                              const estimate::FrameOptions& frame_options) {
  TrainingLabels labels;
  const auto& candidate = candidates[article];
  const auto& mesh = *candidate.garment;
  const auto held_vertex = [&](size_t step, int gripper) -> std::optional<int> {
    const auto& held = sequence.truth[step].held[gripper];
    if (held.empty()) return std::nullopt;
    return world::nearest_model_vertex(mesh, held.front());
  };
  const auto index = [](estimate::Gripper g) { return g == estimate::Gripper::left ? 0 : 1; };
  // The height applied for the present hold and the holding gripper's height above the floor, as
  // the estimator keeps them (the next transition's HangingHold).
  double hold_height_m = NAN;
  double holder_above_floor_m = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < sequence.steps.size(); ++k) {
    const ObservedStep& step = sequence.steps[k];
    const int holder = index(step.holding);
    if (!is_two_gripper_view(step.kind)) {
      const double previous_hold_height_m = std::exchange(hold_height_m, NAN);
      const double previous_above_floor_m =
          std::exchange(holder_above_floor_m, std::numeric_limits<double>::infinity());
      const auto held = held_vertex(k, holder);
      if (!held) {
        labels.skipped.push_back(cat("step ", k + 1, ": the world says nothing is held"));
        continue;
      }
      if (step.kind == StepKind::lowest_point_regrasp && k > 0) {
        const int before = index(sequence.steps[k - 1].holding);
        if (const auto previous = held_vertex(k - 1, before)) {
          labels.transitions.push_back(
              {article, *previous, *held, false, previous_hold_height_m, previous_above_floor_m});
        }
      }
      const std::array<Eigen::Isometry3d, 1> other{step.tool_poses[1 - holder]};
      auto height = estimate::observe_height_reading(
          {sequence.camera, step.frame, sequence.right_camera, step.right_frame},
          step.tool_poses[holder], other, frame_options);
      if (!height) {
        labels.skipped.push_back(cat("step ", k + 1, ": ", height.error().message));
        continue;
      }
      // The world's floor is at z = 0, as the robot's (Estimator::set_holder_above_floor_m).
      holder_above_floor_m = step.tool_poses[holder].translation().z();
      if (!estimate::height_reading_applies(*height, parameters)) {
        labels.skipped.push_back(
            cat("step ", k + 1, ": height from the single camera alone (no stereo tip)"));
        continue;
      }
      hold_height_m = height->height_m();
      labels.height_residuals_m.push_back(
          height->height_m() -
          estimate::floor_clamped_height_m(candidate.hanging, *held, holder_above_floor_m));
      labels.height_observed_m.push_back(height->height_m());
      labels.height_single_m.push_back(height->single.height_m);
      labels.height_stereo_m.push_back(height->stereo_height_m.value_or(NAN));
      const world::GroundTruth& truth = sequence.truth[k];
      labels.height_truths_m.push_back(truth.gripper_position_m[size_t(holder)].z() -
                                       truth.cloth_min_m.z());
      continue;
    }
    // The spread: the holder kept its vertex, the other gripper took the lowest point.
    const auto kept = held_vertex(k, holder), grasped = held_vertex(k, 1 - holder);
    if (!kept || !grasped || *kept == *grasped) {
      labels.skipped.push_back(cat("spread: the grasps do not map to two distinct vertices"));
      continue;
    }
    labels.transitions.push_back(
        {article, *kept, *grasped, true, hold_height_m, holder_above_floor_m});
    auto view =
        estimate::observe_two_gripper_view(sequence.view_camera, step.frame, step.tool_poses[0],
                                           step.tool_poses[1], parameters, frame_options);
    if (!view) {
      labels.skipped.push_back(cat("spread: ", view.error().message));
      continue;
    }
    const int left = *held_vertex(k, 0), right = *held_vertex(k, 1);
    const int bucket = cache.bucket_of(view->separation_m());
    const std::array<std::pair<int, int>, 1> pair{std::pair{left, right}};
    cache.fill(pool, candidate, pair, bucket, sim::ipm_solver_factory());
    const auto simulation = cache.find(candidate, left, right, bucket);
    if (!simulation || simulation->status != sim::SolveStatus::optimal) {
      labels.skipped.push_back(
          cat("spread: the true pair does not simulate at ", cache.separation_of(bucket), " m"));
      continue;
    }
    auto options = estimate::contour_options_for(*view, parameters);
    if (!options) continue;
    auto predicted =
        estimate::predict_state_contour(candidate, {left, right}, *simulation, *view, *options);
    if (!predicted) {
      labels.skipped.push_back(cat("spread: ", predicted.error().message));
      continue;
    }
    align::DtwOptions dtw;
    dtw.band = parameters.dtw_band;
    labels.true_state_cost = align::dtw_cost(
        align::compute_features(*predicted, parameters.feature_weights),
        align::compute_features(view->observed_px, parameters.feature_weights), dtw);
  }
  return labels;
}

Result<estimate::LabelledView> label_view_decision(
    const WorldSequence& sequence, std::span<const estimate::CandidateArticle> candidates,
    const estimate::EstimatorParameters& parameters, estimate::PairSimulationCache& cache,
    ThreadPool& pool, const estimate::FrameOptions& frame_options,
    const std::optional<WeightFitSampling>& weight_fit) {
  int article = -1;
  for (size_t a = 0; a < candidates.size(); ++a) {
    if (candidates[a].id == sequence.garment_id) article = int(a);
  }
  if (article < 0) return Error{cat(sequence.garment_id, " is not among the candidates")};
  if (sequence.steps.empty() || sequence.steps.back().kind != StepKind::second_grasp_and_spread) {
    return Error{"the sequence does not end in a two-gripper view"};
  }
  const world::GroundTruth& truth = sequence.truth.back();
  if (truth.held[0].empty() || truth.held[1].empty()) {
    return Error{"the world says a gripper holds nothing at the view"};
  }
  estimate::Estimator estimator(candidates, parameters, cache, pool, frame_options);
  if (auto replayed = replay(observable_part(sequence), estimator, true); !replayed) {
    return replayed.error();
  }
  const ObservedStep& step = sequence.steps.back();
  auto view =
      estimate::observe_two_gripper_view(sequence.view_camera, step.frame, step.tool_poses[0],
                                         step.tool_poses[1], parameters, frame_options);
  if (!view) return view.error();
  auto scored = estimate::score_contour_states(estimator.belief(), candidates, *view, parameters,
                                               cache, pool);
  if (!scored) return scored.error();
  const estimate::Belief& belief = estimator.belief();
  const garment::GarmentMesh& mesh = *candidates[size_t(article)].garment;
  estimate::LabelledView labelled;
  std::vector<const estimate::ScoredState*> live;
  for (const estimate::ScoredState& state : scored->states) {
    if (state.outcome == estimate::ContourOutcome::infeasible) continue;
    live.push_back(&state);
    labelled.log_prior.push_back(belief.log_probability(state.article, state.state));
    labelled.cost.push_back(state.outcome == estimate::ContourOutcome::scored ? state.cost
                                                                              : scored->worst_cost);
    bool right = false;
    if (state.article == article) {
      const estimate::GraspState g = belief.grasp_state(state.article, state.state);
      right =
          grasp_error(mesh, g.first_vertex, g.second_vertex, truth.held[0].front().catalogue_uv_m,
                      truth.held[1].front().catalogue_uv_m)
              .best_m <= kGraspToleranceM;
    }
    labelled.correct.push_back(right);
  }
  if (!weight_fit) return labelled;
  auto options = estimate::contour_options_for(*view, parameters);
  if (!options) return options.error();
  labelled.observed_px = view->observed_px;
  labelled.kept = estimate::choose_states_to_keep(
      labelled.log_prior, labelled.correct, weight_fit->mass_fraction, weight_fit->max_states);
  labelled.kept_predicted_px.resize(labelled.kept.size());
  const int bucket = cache.bucket_of(view->separation_m());
  pool.parallel_for(labelled.kept.size(), [&](size_t i, size_t) {
    const estimate::ScoredState& state = *live[size_t(labelled.kept[i])];
    if (state.outcome != estimate::ContourOutcome::scored) return;  // stays unscored
    const estimate::GraspState g = belief.grasp_state(state.article, state.state);
    const auto simulation =
        cache.find(candidates[size_t(state.article)], g.first_vertex, g.second_vertex, bucket);
    if (!simulation) return;
    auto predicted = estimate::predict_state_contour(candidates[size_t(state.article)], g,
                                                     *simulation, *view, *options);
    if (predicted) labelled.kept_predicted_px[i] = std::move(predicted).value();
  });
  return labelled;
}

}  // namespace unfurl::eval
