#include "unfurl/estimate/estimator.hpp"

#include <cmath>
#include <stdexcept>

#include "unfurl/core/strings.hpp"
#include "unfurl/estimate/height_model.hpp"

namespace unfurl::estimate {

namespace {

Belief initial_belief(std::span<const CandidateArticle> candidates) {
  if (candidates.empty()) throw std::invalid_argument("Estimator: no candidate articles");
  std::vector<int> counts;
  for (const auto& c : candidates) counts.push_back(c.vertex_count());
  return Belief::uniform_one_gripper(counts);
}

}  // namespace

Estimator::Estimator(std::span<const CandidateArticle> candidates,
                     const EstimatorParameters& parameters, PairSimulationCache& cache,
                     ThreadPool& pool, const FrameOptions& frame_options)
    : candidates_(candidates),
      parameters_(parameters),
      cache_(cache),
      pool_(pool),
      frame_options_(frame_options),
      belief_(initial_belief(candidates)) {}

Result<HeightReading> Estimator::observe_height(const HeadFrames& frames,
                                                const Eigen::Isometry3d& holding,
                                                std::span<const Eigen::Isometry3d> others) {
  if (belief_.phase() != GraspPhase::one_gripper) {
    return Error{"estimator: a height is observed while one gripper holds, but both hold"};
  }
  auto reading = measure_height(frames, holding, others);
  if (!reading) return reading.error();
  if (auto s = set_holder_above_floor_m(holding.translation().z()); !s) return s.error();
  if (!height_reading_applies(*reading, parameters_)) return reading;
  if (auto applied = observe_height_m(reading->height_m()); !applied) return applied.error();
  return reading;
}

Result<HeightReading> Estimator::measure_height(const HeadFrames& frames,
                                                const Eigen::Isometry3d& holding,
                                                std::span<const Eigen::Isometry3d> others) const {
  return observe_height_reading(frames, holding, others, frame_options_);
}

Status Estimator::observe_height_m(double height_m) {
  if (belief_.phase() != GraspPhase::one_gripper) {
    return Error{"estimator: a height is observed while one gripper holds, but both hold"};
  }
  if (auto applied = apply_height_observation(belief_, candidates_, height_m, parameters_,
                                              holder_above_floor_m_);
      !applied) {
    return applied.error();
  }
  belief_.prune_by_mass();
  heights_m_.push_back(height_m);
  hold_height_m_ = height_m;
  return {};
}

Status Estimator::set_holder_above_floor_m(double height_m) {
  if (!std::isfinite(height_m) || height_m <= 0) {
    return Error{
        cat("estimator: the holding gripper must be above the floor, got ", height_m, " m")};
  }
  holder_above_floor_m_ = height_m;
  return {};
}

void Estimator::forget_hold() {
  hold_height_m_.reset();
  holder_above_floor_m_ = std::numeric_limits<double>::infinity();
}

Status Estimator::lowest_point_regrasp() {
  if (belief_.phase() != GraspPhase::one_gripper) {
    return Error{"estimator: a lowest-point regrasp needs one gripper holding, both hold"};
  }
  apply_lowest_point_transition(belief_, candidates_, parameters_,
                                {hold_height_m_, holder_above_floor_m_});
  belief_.prune_by_mass();
  forget_hold();
  return {};
}

Status Estimator::second_grasp(Gripper holding) {
  if (belief_.phase() != GraspPhase::one_gripper) {
    return Error{"estimator: the second grasp needs one gripper holding, both hold already"};
  }
  belief_ = second_grasp_transition(belief_, candidates_, parameters_, holding,
                                    {hold_height_m_, holder_above_floor_m_});
  forget_hold();
  return {};
}

Status Estimator::second_grasp_below(Gripper holding, const BelowHolderGrasp& grasp) {
  if (belief_.phase() != GraspPhase::one_gripper) {
    return Error{"estimator: the second grasp needs one gripper holding, both hold already"};
  }
  belief_ = below_holder_transition(belief_, candidates_, parameters_, holding, grasp);
  forget_hold();
  return {};
}

Status Estimator::release(Gripper released) {
  if (belief_.phase() != GraspPhase::two_grippers) {
    return Error{"estimator: letting one gripper go needs both grippers holding"};
  }
  belief_ = release_transition(belief_, candidates_, released);
  belief_.prune_by_mass();
  forget_hold();
  return {};
}

Result<ContourUpdateStats> Estimator::observe_two_gripper_view(
    const vision::PinholeCamera& camera, const cv::Mat3b& frame, const Eigen::Isometry3d& left_tool,
    const Eigen::Isometry3d& right_tool) {
  if (belief_.phase() != GraspPhase::two_grippers) {
    return Error{"estimator: a two-gripper view needs both grippers holding (second_grasp first)"};
  }
  auto view = estimate::observe_two_gripper_view(camera, frame, left_tool, right_tool, parameters_,
                                                 frame_options_);
  if (!view) return view.error();
  auto stats = apply_contour_observation(belief_, candidates_, *view, parameters_, cache_, pool_,
                                         sim::ipm_solver_factory(), progress_);
  if (!stats) return stats.error();
  belief_.prune_by_mass();
  last_view_ = std::move(view).value();
  return stats;
}

}  // namespace unfurl::estimate
