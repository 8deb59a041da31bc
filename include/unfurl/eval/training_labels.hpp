// Labels for the parameter fit, from a world sequence on a training garment and the world's
// ground truth: which vertex was held before and after each lowest-point grasp, the observed
// height beside the simulated one of the vertex really held, and the DTW cost of the true grasp
// state in the two-gripper view.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/candidate.hpp"
#include "unfurl/estimate/estimator_parameters.hpp"
#include "unfurl/estimate/observation.hpp"
#include "unfurl/estimate/pair_simulation_cache.hpp"
#include "unfurl/estimate/parameter_fit.hpp"
#include "unfurl/eval/world_sequence.hpp"

namespace unfurl::eval {

struct TrainingLabels {
  std::vector<estimate::LabelledTransition> transitions;
  std::vector<double> height_residuals_m;  // observed − h_sim(true held vertex)
  // Beside each residual, the height observed and the world's own height then (holding gripper −
  // the cloth's lowest point): observed − truth is the camera's error, truth − h_sim the model's.
  std::vector<double> height_observed_m, height_truths_m;
  // The observed height's two readings (estimate::HeightReading): single camera, and stereo
  // (NaN where none was triangulated).
  std::vector<double> height_single_m, height_stereo_m;
  std::optional<double> true_state_cost;  // DTW cost of the true (left, right) state
  std::vector<std::string> skipped;       // observations that could not be labelled, and why
};

// `article` is the index of the sequence's garment among `candidates`. The contour cost uses
// `parameters`' contour settings (points, weights, band).
TrainingLabels label_sequence(const WorldSequence& sequence,
                              std::span<const estimate::CandidateArticle> candidates, int article,
                              const estimate::EstimatorParameters& parameters,
                              estimate::PairSimulationCache& cache, ThreadPool& pool,
                              const estimate::FrameOptions& frame_options = {});

// The sequence's two-gripper view as a decision among `candidates` (unfurl-fit's contour fit):
// the sequence replayed through an estimator with `parameters` up to the view, every live state
// scored against it (estimate::score_contour_states), and marked right where it is the
// sequence's article with both grasp points within kGraspToleranceM of the held ones, over the
// garment's symmetries (as score_sequence counts a success). Errors name the step, or say the
// sequence's garment is not among the candidates.
//
// With `weight_fit` (the feature-weight fit, estimate/feature_weight_fit.hpp), the view also
// brings the observed contour and the predicted contours of the states
// estimate::choose_states_to_keep picks with its two numbers.
struct WeightFitSampling {
  double mass_fraction = 0.999;
  size_t max_states = 3000;
};
Result<estimate::LabelledView> label_view_decision(
    const WorldSequence& sequence, std::span<const estimate::CandidateArticle> candidates,
    const estimate::EstimatorParameters& parameters, estimate::PairSimulationCache& cache,
    ThreadPool& pool, const estimate::FrameOptions& frame_options = {},
    const std::optional<WeightFitSampling>& weight_fit = std::nullopt);

}  // namespace unfurl::eval
