#include "unfurl/eval/disambiguation.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

#include "unfurl/align/dtw.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/estimate/view_picture.hpp"
#include "unfurl/eval/observation_file.hpp"
#include "unfurl/sim/tables.hpp"
#include "unfurl/world/cloth_world.hpp"

namespace unfurl::eval {

std::vector<Eigen::Vector2d> symmetric_images(const garment::GarmentMesh& mesh,
                                              const Eigen::Vector2d& uv_m) {
  const double top_m = mesh.rest_uv_m.row(1).maxCoeff();
  std::vector<Eigen::Vector2d> images{uv_m, Eigen::Vector2d(-uv_m.x(), uv_m.y())};
  if (mesh.type == garment::GarmentType::towel) {
    images.emplace_back(uv_m.x(), top_m - uv_m.y());
    images.emplace_back(-uv_m.x(), top_m - uv_m.y());
  }
  return images;
}

GraspError grasp_error(const garment::GarmentMesh& mesh, int left_vertex, int right_vertex,
                       const Eigen::Vector2d& left_truth_uv,
                       const Eigen::Vector2d& right_truth_uv) {
  const Eigen::Vector2d left = mesh.rest_uv_m.col(left_vertex);
  const Eigen::Vector2d right = mesh.rest_uv_m.col(right_vertex);
  const auto left_images = symmetric_images(mesh, left_truth_uv);
  const auto right_images = symmetric_images(mesh, right_truth_uv);
  GraspError error;
  error.best_m = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < left_images.size(); ++k) {
    const double e = std::max((left - left_images[k]).norm(), (right - right_images[k]).norm());
    if (k == 0) error.direct_m = e;
    error.best_m = std::min(error.best_m, e);
  }
  return error;
}

double mass_near_truth(const estimate::Belief& belief, int article,
                       const garment::GarmentMesh& mesh, const world::GroundTruth& truth,
                       estimate::Gripper holding) {
  const int holder = holding == estimate::Gripper::left ? 0 : 1;
  double mass = 0;
  for (int s = 0; s < belief.state_count(article); ++s) {
    const double p = belief.probability(article, s);
    if (p <= 0) continue;
    const estimate::GraspState grasp = belief.grasp_state(article, s);
    if (belief.phase() == estimate::GraspPhase::one_gripper) {
      if (truth.held[holder].empty()) continue;
      const Eigen::Vector2d held = mesh.rest_uv_m.col(grasp.first_vertex);
      for (const auto& image : symmetric_images(mesh, truth.held[holder].front().catalogue_uv_m)) {
        if ((held - image).norm() <= kGraspToleranceM) {
          mass += p;
          break;
        }
      }
    } else if (!truth.held[0].empty() && !truth.held[1].empty()) {
      const GraspError error =
          grasp_error(mesh, grasp.first_vertex, grasp.second_vertex,
                      truth.held[0].front().catalogue_uv_m, truth.held[1].front().catalogue_uv_m);
      if (error.best_m <= kGraspToleranceM) mass += p;
    }
  }
  return mass;
}

namespace {

GraspError map_grasp_error(const garment::GarmentMesh& mesh, const estimate::GraspState& grasp,
                           const world::GroundTruth& truth) {
  return grasp_error(mesh, grasp.first_vertex, grasp.second_vertex,
                     truth.held[0].front().catalogue_uv_m, truth.held[1].front().catalogue_uv_m);
}

}  // namespace

ViewScore score_view(const estimate::Belief& belief,
                     std::span<const estimate::CandidateArticle> candidates, int true_article,
                     const world::GroundTruth& truth) {
  ViewScore score;
  if (belief.phase() != estimate::GraspPhase::two_grippers || true_article < 0 ||
      truth.held[0].empty() || truth.held[1].empty()) {
    return score;
  }
  const auto best = belief.map_of_likeliest_article();
  score.scored = true;
  score.article_probability = belief.article_marginal()[size_t(best.article)];
  score.article_correct = best.article == true_article;
  score.grasp_error_m = std::numeric_limits<double>::infinity();
  if (score.article_correct) {
    score.grasp_error_m =
        map_grasp_error(*candidates[size_t(true_article)].garment, best.grasp, truth).best_m;
    score.grasp_correct = score.grasp_error_m <= kGraspToleranceM;
  }
  return score;
}

Disambiguation score_sequence(const WorldSequence& sequence,
                              std::span<const estimate::CandidateArticle> candidates,
                              const estimate::EstimatorParameters& parameters,
                              estimate::PairSimulationCache& cache, ThreadPool& pool,
                              const estimate::FrameOptions& frame_options,
                              const estimate::ContourProgress& progress) {
  const auto started = std::chrono::steady_clock::now();
  Disambiguation result;
  result.garment_id = sequence.garment_id;
  result.seed = sequence.seed;
  result.grasp_error_m = result.direct_grasp_error_m = std::numeric_limits<double>::infinity();
  for (size_t a = 0; a < candidates.size(); ++a) {
    if (candidates[a].id == sequence.garment_id) result.true_article = int(a);
  }
  if (result.true_article >= 0 && candidates[size_t(result.true_article)].garment) {
    result.hangs = compare_hangs(sequence, candidates[size_t(result.true_article)]);
  }
  const auto finish = [&](std::string failure) {
    result.failure = std::move(failure);
    result.estimator_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  };

  estimate::Estimator estimator(candidates, parameters, cache, pool, frame_options);
  estimator.set_progress(progress);
  const bool below_holder =
      std::any_of(sequence.steps.begin(), sequence.steps.end(), [](const ObservedStep& step) {
        return step.kind == StepKind::below_holder_grasp_and_spread;
      });
  const auto trace = [&](size_t k, BeliefUpdate update, const estimate::Estimator& e) {
    if (result.true_article < 0 || k >= sequence.truth.size()) return;
    if (below_holder && update == BeliefUpdate::two_gripper_view &&
        sequence.steps[k].kind == StepKind::second_grasp_and_spread) {
      result.lowest_pair_view =
          score_view(e.belief(), candidates, result.true_article, sequence.truth[k]);
    }
    TruthMass step;
    step.step = k;
    step.update = update;
    const garment::GarmentMesh& mesh = *candidates[size_t(result.true_article)].garment;
    const world::GroundTruth& truth = sequence.truth[k];
    step.article = e.belief().article_marginal()[size_t(result.true_article)];
    step.near_truth =
        mass_near_truth(e.belief(), result.true_article, mesh, truth, sequence.steps[k].holding);
    for (int g = 0; g < 2; ++g) {
      step.pinned_count[size_t(g)] = int(truth.held[size_t(g)].size());
      if (!truth.held[size_t(g)].empty()) {
        step.held_vertex[size_t(g)] =
            world::nearest_model_vertex(mesh, truth.held[size_t(g)].front());
      }
    }
    result.truth_trace.push_back(step);
  };
  auto replayed = replay(observable_part(sequence), estimator, false, trace);
  if (!replayed) return finish(replayed.error().message);
  result.states_before_view = replayed->states_before_view;
  if (replayed->contour) result.contour = *replayed->contour;
  result.heights_m = estimator.heights_m();
  result.view = estimator.last_view();
  const estimate::Belief& belief = estimator.belief();
  if (belief.phase() != estimate::GraspPhase::two_grippers) {
    return finish("the sequence has no two-gripper view");
  }
  const auto best = belief.map_of_likeliest_article();
  result.map_article = best.article;
  result.map_grasp = best.grasp;
  result.map_state_probability = best.probability;
  result.map_article_probability = belief.article_marginal()[best.article];
  result.article_correct = best.article == result.true_article;

  const world::GroundTruth& truth = sequence.truth.back();
  for (int g = 0; g < 2; ++g) result.held_vertex_count[g] = int(truth.held[g].size());
  if (result.true_article >= 0 && !truth.held[0].empty() && !truth.held[1].empty()) {
    const auto& mesh = *candidates[result.true_article].garment;
    for (int g = 0; g < 2; ++g) {
      result.truth_vertices[g] = world::nearest_model_vertex(mesh, truth.held[g].front());
    }
    if (result.article_correct) {
      const GraspError error = map_grasp_error(mesh, best.grasp, truth);
      result.direct_grasp_error_m = error.direct_m;
      result.grasp_error_m = error.best_m;
      result.grasp_correct = result.grasp_error_m <= kGraspToleranceM;
    }
  }
  if (result.view) {
    const align::ContourFeatures observed =
        align::compute_features(result.view->observed_px, parameters.feature_weights);
    align::DtwOptions dtw;
    dtw.band = parameters.dtw_band;
    const auto cost_of = [&](const vision::Contour& predicted) {
      return align::dtw_cost(align::compute_features(predicted, parameters.feature_weights),
                             observed, dtw);
    };
    if (auto predicted = estimate::cached_state_contour(candidates[best.article], best.grasp,
                                                        *result.view, cache, parameters)) {
      result.map_predicted_px = std::move(predicted).value();
      result.map_cost = cost_of(result.map_predicted_px);
    }
    if (result.truth_vertices[0] >= 0 && result.truth_vertices[1] >= 0) {
      const estimate::GraspState truth_state{result.truth_vertices[0], result.truth_vertices[1]};
      // A true state the belief had lost before the view was not simulated for it: one more.
      const std::pair<int, int> truth_pair{
          std::minmax(truth_state.first_vertex, truth_state.second_vertex)};
      cache.fill(pool, candidates[result.true_article], std::span(&truth_pair, 1),
                 cache.bucket_of(result.view->separation_m()), sim::ipm_solver_factory());
      if (auto predicted = estimate::cached_state_contour(
              candidates[result.true_article], truth_state, *result.view, cache, parameters)) {
        result.truth_predicted_px = std::move(predicted).value();
        result.truth_cost = cost_of(result.truth_predicted_px);
      }
    }
  }
  return finish("");
}

}  // namespace unfurl::eval
