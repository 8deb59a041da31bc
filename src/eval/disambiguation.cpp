#include "unfurl/eval/disambiguation.hpp"

#include <chrono>
#include <limits>

#include "unfurl/core/strings.hpp"
#include "unfurl/estimate/view_picture.hpp"
#include "unfurl/eval/observation_file.hpp"
#include "unfurl/world/cloth_world.hpp"

namespace unfurl::eval {

GraspError grasp_error(const garment::GarmentMesh& mesh, int left_vertex, int right_vertex,
                       const Eigen::Vector2d& left_truth_uv,
                       const Eigen::Vector2d& right_truth_uv) {
  const Eigen::Vector2d left = mesh.rest_uv_m.col(left_vertex);
  const Eigen::Vector2d right = mesh.rest_uv_m.col(right_vertex);
  const double top_m = mesh.rest_uv_m.row(1).maxCoeff();
  const bool towel = mesh.type == garment::GarmentType::towel;
  GraspError error;
  error.best_m = std::numeric_limits<double>::infinity();
  for (int mirror_x = 0; mirror_x < 2; ++mirror_x) {
    for (int mirror_y = 0; mirror_y < (towel ? 2 : 1); ++mirror_y) {
      const auto image = [&](Eigen::Vector2d p) {
        if (mirror_x) p.x() = -p.x();
        if (mirror_y) p.y() = top_m - p.y();
        return p;
      };
      const double e =
          std::max((left - image(left_truth_uv)).norm(), (right - image(right_truth_uv)).norm());
      if (!mirror_x && !mirror_y) error.direct_m = e;
      error.best_m = std::min(error.best_m, e);
    }
  }
  return error;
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
  const auto finish = [&](std::string failure) {
    result.failure = std::move(failure);
    result.estimator_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return result;
  };

  estimate::Estimator estimator(candidates, parameters, cache, pool, frame_options);
  estimator.set_progress(progress);
  auto replayed = replay(observable_part(sequence), estimator);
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
      const GraspError error =
          grasp_error(mesh, best.grasp.first_vertex, best.grasp.second_vertex,
                      truth.held[0].front().catalogue_uv_m, truth.held[1].front().catalogue_uv_m);
      result.direct_grasp_error_m = error.direct_m;
      result.grasp_error_m = error.best_m;
      result.grasp_correct = result.grasp_error_m <= kGraspToleranceM;
    }
  }
  if (result.view) {
    if (auto predicted = estimate::cached_state_contour(candidates[best.article], best.grasp,
                                                        *result.view, cache, parameters)) {
      result.map_predicted_px = std::move(predicted).value();
    }
  }
  return finish("");
}

}  // namespace unfurl::eval
