// GarmentRunSteps::match_laid: which state lies on the table (plan/laid_state_match.hpp), the
// alternatives' hangs simulated at the separation the grippers held the cloth at while laying it
// (the pair simulation cache's bucket of it: a step's alternatives cost one batch on the solver
// pool the first time, and nothing once the cache has kept them under tables_dir).
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "garment_run_support.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/garment_run_steps.hpp"
#include "unfurl/plan/grasp_targets.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::daemon {

using namespace run_support;

void GarmentRunSteps::replace_rest_of_plan(size_t keep, plan::GraspState from, plan::Plan rest) {
  nlohmann::json rest_json = plan_to_json(*planning_, from, rest);
  plan_->steps.resize(std::min(keep, plan_->steps.size()));
  for (plan::PlanStep& s : rest.steps) plan_->steps.push_back(std::move(s));
  plan_->cost = 0;
  for (const plan::PlanStep& s : plan_->steps) plan_->cost += s.cost;
  std::lock_guard lock(mutex_);
  plan_snapshot_["replanned_at_step"] = keep + 1;
  plan_snapshot_["replanned"] = std::move(rest_json);
}

const estimate::CandidateArticle* GarmentRunSteps::planned_candidate(int* index) const {
  for (size_t a = 0; a < candidates_.size(); ++a) {
    if (candidates_[a].id != planning_->article_id) continue;
    if (index) *index = int(a);
    return &candidates_[a];
  }
  return nullptr;
}

std::pair<int, size_t> GarmentRunSteps::fill_pair_cache(const estimate::CandidateArticle& article,
                                                        std::span<const std::pair<int, int>> pairs,
                                                        double separation_m, StepContext& ctx) {
  const int bucket = cache_->bucket_of(separation_m);
  ctx.check_in();
  const size_t simulated =
      cache_->fill(ctx.solver_pool(), article, pairs, bucket, sim::ipm_solver_factory());
  ctx.check_in();
  return {bucket, simulated};
}

std::optional<plan::LaidStateMatch> GarmentRunSteps::match_laid(
    const plan::PlanStep& step, int index, const plan::LaidDown& laid,
    const vision::PinholeCamera& camera, const cv::Mat1b& mask,
    std::span<const vision::MaskRegion> exclude, StepContext& ctx, nlohmann::json& record) {
  int article_index = -1;
  const estimate::CandidateArticle* article = planned_candidate(&article_index);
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
  // The first lay-down's start is the belief's estimate: its likeliest states too, charged by
  // how much less likely than the estimate they are.
  std::vector<plan::PriorState> also;
  if (index == 0 && estimator_ && options.belief_states > 0) {
    const estimate::Belief& belief = estimator_->belief();
    if (belief.phase() == estimate::GraspPhase::two_grippers &&
        article_index < belief.article_count()) {
      std::vector<std::pair<double, int>> ranked;
      double estimate_log_p = -std::numeric_limits<double>::infinity();
      for (int s = 0; s < belief.state_count(article_index); ++s) {
        const double log_p = belief.log_probability(article_index, s);
        ranked.emplace_back(log_p, s);
        const estimate::GraspState g = belief.grasp_state(article_index, s);
        if (g.first_vertex == step.from.left && g.second_vertex == step.from.right)
          estimate_log_p = log_p;
      }
      const size_t k = std::min(ranked.size(), size_t(options.belief_states));
      std::partial_sort(ranked.begin(), ranked.begin() + std::ptrdiff_t(k), ranked.end(),
                        std::greater<>());
      // An estimate the belief does not hold (never, as plan() picks it) is as likely as its MAP.
      if (!std::isfinite(estimate_log_p) && k > 0) estimate_log_p = ranked.front().first;
      for (size_t r = 0; r < k; ++r) {
        const estimate::GraspState g = belief.grasp_state(article_index, ranked[r].second);
        if (!std::isfinite(ranked[r].first)) break;
        also.push_back(
            {{g.first_vertex, g.second_vertex},
             options.belief_penalty_per_nat * std::max(0.0, estimate_log_p - ranked[r].first)});
        pairs.emplace_back(g.first_vertex, g.second_vertex);
      }
    }
  }
  const auto [bucket, simulated] = fill_pair_cache(*article, pairs, laid.separation_m, ctx);
  const plan::HangOf hang_of = [&](plan::GraspState s) -> std::optional<Eigen::Matrix3Xd> {
    const auto hang = cache_->find(*article, s.left, s.right, bucket);
    if (!hang || hang->status != sim::SolveStatus::optimal) return std::nullopt;
    return hang->positions_m.cast<double>();
  };
  auto match = plan::match_laid_state(camera, planning_->robot_at_table.table,
                                      planner_config_.lay_down, laid, step.from,
                                      planning_->geodesic_m, planning_->garment->mesh.triangles,
                                      mask, hang_of, options, exclude, also);
  if (!match) {
    ctx.progress(cat("laid state: ", match.error().message, "; the estimate's layout is used"));
    return std::nullopt;
  }
  const plan::LaidStateCandidate& best = match->best();
  const auto percent = [](double x) { return std::round(x * 1000) / 10; };
  const bool moved = best.state != step.from;
  ctx.progress(cat("laid state: (", step.from.left, ", ", step.from.right, ")'s layout covers ",
                   percent(match->estimate_overlap),
                   "% of the seen garment's and its own (intersection over union), ",
                   match->candidates.size(), " states laid (", also.size(),
                   " of them the belief's likeliest; ", simulated, " simulated ",
                   std::round(bucket * cache_->bucket_width_m() * 100), " cm apart)",
                   moved ? cat("; (", best.state.left, ", ", best.state.right, "), ",
                               std::round(best.offset_m * 1000) / 10, " cm off (penalty ",
                               std::round(best.penalty * 1000) / 1000, "), covers ",
                               percent(best.overlap), "%: its layout locates the next grasps")
                         : std::string("; none covers it better")));
  record = {{"estimate", {step.from.left, step.from.right}},
            {"estimate_overlap", std::round(match->estimate_overlap * 1e4) / 1e4},
            {"best", {best.state.left, best.state.right}},
            {"best_overlap", std::round(best.overlap * 1e4) / 1e4},
            {"best_offset_m", std::round(best.offset_m * 1e4) / 1e4},
            {"best_penalty", std::round(best.penalty * 1e4) / 1e4},
            {"belief_states", also.size()},
            {"states", match->candidates.size()},
            {"simulated", simulated}};
  return std::move(*match);
}

std::optional<plan::Plan> GarmentRunSteps::plan_from_laid(
    const plan::LaidStateCandidate& laid, const vision::PinholeCamera& camera,
    std::span<const vision::MaskRegion> exclude, StepContext& ctx, nlohmann::json& record) {
  const std::string state = cat("(", laid.state.left, ", ", laid.state.right, ")");
  // Graspable inside the outline is not enough: the next pair is found along the outline
  // (locate_grasp_targets), and the towel at e2e seed 71 was planned again to a corner 29 px in.
  const std::vector<uint8_t> locatable =
      plan::locatable_vertices(camera, laid.laid, planning_->garment->mesh.triangles, {}, exclude);
  if (auto s = planning_->planner->use_laid_start(laid.state, laid.laid, locatable); !s) {
    ctx.progress(cat("laid state: ", s.error().message));
    record["replanned"] = s.error().message;
    return std::nullopt;
  }
  ctx.check_in();
  plan::PlanOutcome outcome = planning_->planner->plan(laid.state, planning_->garment->desired);
  // The state lies so only now: a later plan from it (a start over) lays it down again.
  planning_->planner->forget_laid_start();
  ctx.check_in();
  if (!outcome.ok() || outcome.plan->steps.empty()) {
    const std::string why = outcome.ok()
                                ? cat(state, " is the desired pair, on the table")
                                : cat("no plan from ", state, " as it lies (",
                                      plan::to_string(outcome.reason), "): ", outcome.explanation);
    ctx.progress(cat("laid state: ", why));
    record["replanned"] = why;
    return std::nullopt;
  }
  const plan::PlanStep& first = outcome.plan->steps.front();
  ctx.progress(cat("laid state: planned again from ", state, " as it lies: ",
                   outcome.plan->steps.size(), " step", outcome.plan->steps.size() == 1 ? "" : "s",
                   ", the next pair (", first.to.left, ", ", first.to.right, ")"));
  record["replanned"] = {{"steps", outcome.plan->steps.size()},
                         {"next", {first.to.left, first.to.right}}};
  return std::move(*outcome.plan);
}

}  // namespace unfurl::daemon
