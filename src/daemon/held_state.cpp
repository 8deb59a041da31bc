// GarmentRunSteps::replan_from_held: which state hangs after a table regrasp
// (plan/held_state_match.hpp), and the rest of the plan made again from it when it is not the
// pair the plan meant. The alternatives' hangs come from the pair simulation cache at the
// grippers' separation, as the laid-state match's do (laid_state.cpp).
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "garment_run_support.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/garment_run_steps.hpp"
#include "unfurl/estimate/observation.hpp"
#include "unfurl/estimate/taut_separation.hpp"
#include "unfurl/plan/held_state_match.hpp"
#include "unfurl/plan/laid_state_match.hpp"
#include "unfurl/vision/segmentation.hpp"

namespace unfurl::daemon {

using namespace run_support;

namespace {

// A state whose cloth between the held points the lift's spread contradicts by more than this
// many standard deviations (estimate/taut_separation.hpp) is not a candidate.
constexpr double kTautMismatchSd = 3.0;

}  // namespace

bool GarmentRunSteps::replan_from_held(plan::GraspState intended, const Frame& frame, int index,
                                       StepContext& ctx, nlohmann::json& record) {
  const estimate::CandidateArticle* article = planned_candidate();
  if (!article || !article->model || !planning_->garment || !planning_->model || !estimator_) {
    return false;
  }
  auto left_tool = measured_tool(hw::Side::left);
  auto right_tool = measured_tool(hw::Side::right);
  if (!left_tool || !right_tool) return false;
  const cv::Mat3b image = to_mat(frame.frame.left);
  auto view = estimate::observe_two_gripper_view(frame.cameras.left, image, *left_tool, *right_tool,
                                                 estimator_->parameters());
  if (!view) {
    ctx.progress(cat("held state: ", view.error().message, "; the plan's pair is taken as held"));
    return false;
  }
  const cv::Mat1b mask = vision::segment_garment(image, {}, view->exclude);
  const plan::LaidStateMatchOptions& options = planner_config_.laid_match;
  // Where the lift's spread went taut, the cloth between the held points is about as long as the
  // grippers were apart then; where it did not, it is longer than they are apart. E2e towel seed
  // 72: (14, 62), 0.38 m along the cloth, was meant, and the cloth went taut at 0.21 m.
  const TautSpread& spread = last_lift_spread_;
  const auto agrees_with_spread = [&](plan::GraspState s) {
    const double cloth_m = planning_->geodesic_m(s.left, s.right);
    const double step_m = config_.hang.taut_step_m;
    if (spread.taut) {
      return std::abs(estimate::taut_mismatch_sd(cloth_m, spread.felt_m, step_m)) <=
             kTautMismatchSd;
    }
    return estimate::taut_mismatch_sd(cloth_m, spread.separation_m, step_m) >= -kTautMismatchSd;
  };
  std::vector<std::pair<int, int>> pairs;
  for (const plan::GraspState& s : plan::nearby_states(planning_->geodesic_m, intended, options)) {
    if (agrees_with_spread(s)) pairs.emplace_back(s.left, s.right);
  }
  const std::string spread_text =
      spread.taut
          ? cat("the cloth going taut ", std::round(spread.felt_m * 100) / 100, " m apart")
          : cat("the cloth slack ", std::round(spread.separation_m * 100) / 100, " m apart");
  if (pairs.empty()) {
    ctx.progress(cat("held state: no state near (", intended.left, ", ", intended.right,
                     ") agrees with ", spread_text, "; the plan's pair is taken as held"));
    record = {{"intended", {intended.left, intended.right}},
              {"agreeing", 0},
              {"intended_agrees", agrees_with_spread(intended)},
              {"spread", spread_text}};
    return false;
  }
  const double separation_m = view->separation_m();
  const auto [bucket, simulated] = fill_pair_cache(*article, pairs, separation_m, ctx);
  const plan::PlacedHangOf placed = [&](plan::GraspState s) -> std::optional<Eigen::Matrix3Xd> {
    if (!agrees_with_spread(s)) return std::nullopt;
    const auto hang = cache_->find(*article, s.left, s.right, bucket);
    if (!hang || hang->status != sim::SolveStatus::optimal) return std::nullopt;
    return estimate::place_pair_configuration(*hang, s.left, s.right, view->left_gripper_m,
                                              view->right_gripper_m);
  };
  auto match = plan::match_held_state(view->camera, intended, planning_->geodesic_m,
                                      planning_->garment->mesh.triangles, mask, placed, options,
                                      view->exclude);
  if (!match) {
    ctx.progress(cat(match.error().message, "; the plan's pair is taken as held"));
    return false;
  }
  const plan::HeldStateCandidate& best = match->best();
  const auto percent = [](double x) { return std::round(x * 1000) / 10; };
  const double off_m = std::max(planning_->geodesic_m(intended.left, best.state.left),
                                planning_->geodesic_m(intended.right, best.state.right));
  record = {{"intended", {intended.left, intended.right}},
            {"intended_overlap", std::round(match->intended_overlap * 1e4) / 1e4},
            {"best", {best.state.left, best.state.right}},
            {"best_overlap", std::round(best.overlap * 1e4) / 1e4},
            {"best_off_m", std::round(off_m * 1e4) / 1e4},
            {"states", match->candidates.size()},
            {"agreeing", pairs.size()},
            {"intended_agrees", agrees_with_spread(intended)},
            {"simulated", simulated}};
  ctx.progress(cat(
      "held state: (", intended.left, ", ", intended.right, ")",
      agrees_with_spread(intended)
          ? cat("'s hang covers ", percent(match->intended_overlap), "% of the seen one")
          : cat(" disagrees with ", spread_text),
      " (", match->candidates.size(), " states agreeing with ", spread_text, " hung ",
      std::round(separation_m * 100), " cm apart, ", simulated, " simulated)",
      best.state == intended
          ? std::string("; none covers it better")
          : cat("; (", best.state.left, ", ", best.state.right, "), ",
                std::round(off_m * 1000) / 10, " cm off, covers ", percent(best.overlap), "%")));
  if (best.state == intended || off_m <= kSameGrasp_m) return false;

  // Held so, the next lay-down is of this state at this separation; too deep to lay down so (the
  // t-shirt's hangs 0.6–0.74 m deep held 0.28–0.44 m apart, twenty-sixth session's demos), held
  // hang.lay_down_sep_m apart, as Plan falls back to (the lay-down's first move brings the
  // grippers together).
  const std::vector<double> separations = lay_down_separations(separation_m);
  // The plan goes on with the held hang it had (the lift's, for the next lay-down of `intended`)
  // when no plan starts from this one.
  const std::optional<sim::PairRecord> planned_hang = planning_->planner->held_hang();
  std::optional<plan::PlanOutcome> outcome;
  std::string why;
  for (const double held_m : separations) {
    if (auto s = use_hang_at(best.state, held_m); !s) {
      why = cat("(", best.state.left, ", ", best.state.right, "): ", s.error().message);
      continue;
    }
    ctx.check_in();
    outcome = planning_->planner->plan(best.state, planning_->garment->desired);
    ctx.check_in();
    if (outcome->ok()) {
      if (held_m != separation_m) {
        ctx.progress(cat("held state: (", best.state.left, ", ", best.state.right,
                         ") cannot be laid down as held; held ", held_m, " m apart it can"));
      }
      break;
    }
    why = cat(why.empty() ? "" : cat(why, "; "), "no plan from (", best.state.left, ", ",
              best.state.right, ") held ", std::round(held_m * 100) / 100, " m apart (",
              plan::to_string(outcome->reason), "): ", outcome->explanation);
    if (outcome->reason != plan::NoPlanReason::start_cannot_be_laid) break;
  }
  if (!outcome || !outcome->ok()) {
    if (planned_hang) (void)planning_->planner->use_held_hang(*planned_hang);
    ctx.progress(cat("held state: ", why, "; the plan goes on"));
    record["replanned"] = why;
    return false;
  }
  const size_t more = outcome->plan->steps.size();
  ctx.progress(cat("held state: planned again from (", best.state.left, ", ", best.state.right,
                   ") as held: ", more, " more step", more == 1 ? "" : "s"));
  record["replanned"] = {{"steps", more}};
  plan_->steps[size_t(index)].to = best.state;
  replace_rest_of_plan(size_t(index) + 1, best.state, std::move(*outcome->plan));
  return true;
}

}  // namespace unfurl::daemon
