// GarmentRunSteps::match_laid: which state lies on the table (plan/laid_state_match.hpp), the
// alternatives' hangs simulated at the separation the grippers held the cloth at while laying it
// (the pair simulation cache's bucket of it: a step's alternatives cost one batch on the solver
// pool the first time, and nothing once the cache has kept them under tables_dir).
#include <cmath>

#include "garment_run_support.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/garment_run_steps.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::daemon {

using namespace run_support;

std::optional<plan::LaidStateMatch> GarmentRunSteps::match_laid(
    const plan::PlanStep& step, const plan::LaidDown& laid, const vision::PinholeCamera& camera,
    const cv::Mat1b& mask, std::span<const vision::MaskRegion> exclude, StepContext& ctx,
    nlohmann::json& record) {
  const estimate::CandidateArticle* article = nullptr;
  for (const estimate::CandidateArticle& c : candidates_) {
    if (c.id == planning_->article_id) article = &c;
  }
  if (!article || !article->model || !planning_->garment) {
    ctx.progress(cat("laid state: no model of ", planning_->article_id,
                     " to lay its neighbouring states down; the estimate's layout is used"));
    return std::nullopt;
  }
  const plan::LaidStateMatchOptions& options = planner_config_.laid_match;
  std::vector<std::pair<int, int>> pairs;
  for (const plan::GraspState& s : plan::nearby_states(planning_->geodesic_m, step.from, options)) {
    pairs.emplace_back(s.left, s.right);
  }
  const int bucket = cache_->bucket_of(laid.separation_m);
  ctx.check_in();
  const size_t simulated =
      cache_->fill(ctx.solver_pool(), *article, pairs, bucket, sim::ipm_solver_factory());
  ctx.check_in();
  const plan::HangOf hang_of = [&](plan::GraspState s) -> std::optional<Eigen::Matrix3Xd> {
    const auto hang = cache_->find(*article, s.left, s.right, bucket);
    if (!hang || hang->status != sim::SolveStatus::optimal) return std::nullopt;
    return hang->positions_m.cast<double>();
  };
  auto match = plan::match_laid_state(
      camera, planning_->robot_at_table.table, planner_config_.lay_down, laid, step.from,
      planning_->geodesic_m, planning_->garment->mesh.triangles, mask, hang_of, options, exclude);
  if (!match) {
    ctx.progress(cat("laid state: ", match.error().message, "; the estimate's layout is used"));
    return std::nullopt;
  }
  const plan::LaidStateCandidate& best = match->best();
  const auto percent = [](double x) { return std::round(x * 1000) / 10; };
  const bool moved = best.state != step.from;
  ctx.progress(cat("laid state: (", step.from.left, ", ", step.from.right, ")'s layout covers ",
                   percent(match->estimate_overlap),
                   "% of the seen garment's and its own (intersection over ", "union), ",
                   match->candidates.size(), " neighbouring states laid (", simulated,
                   " simulated ", std::round(bucket * cache_->bucket_width_m() * 100), " cm apart)",
                   moved ? cat("; (", best.state.left, ", ", best.state.right, "), ",
                               std::round(best.offset_m * 1000) / 10, " cm off, covers ",
                               percent(best.overlap), "%: its layout locates the next grasps")
                         : std::string("; none covers it better")));
  record = {{"estimate", {step.from.left, step.from.right}},
            {"estimate_overlap", std::round(match->estimate_overlap * 1e4) / 1e4},
            {"best", {best.state.left, best.state.right}},
            {"best_overlap", std::round(best.overlap * 1e4) / 1e4},
            {"best_offset_m", std::round(best.offset_m * 1e4) / 1e4},
            {"states", match->candidates.size()},
            {"simulated", simulated}};
  return std::move(*match);
}

}  // namespace unfurl::daemon
