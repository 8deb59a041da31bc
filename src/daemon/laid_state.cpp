// GarmentRunSteps::match_laid: which state lies on the table (plan/laid_state_match.hpp), the
// alternatives' hangs simulated at the separation the grippers held the cloth at while laying it
// (the pair simulation cache's bucket of it: a step's alternatives cost one batch on the solver
// pool the first time, and nothing once the cache has kept them under tables_dir).
// At the first lay-down the articles next in the belief are laid down too (match_other_articles),
// and the run can go on planning for one of them (plan_for_other_article).
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <utility>

#include "garment_run_support.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/article_planning.hpp"
#include "unfurl/daemon/garment_run_steps.hpp"
#include "unfurl/plan/grasp_targets.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::daemon {

using namespace run_support;

namespace {

// The `k` likeliest live states of `article` in a two-gripper belief, most likely first.
std::vector<std::pair<double, plan::GraspState>> likeliest_states(const estimate::Belief& belief,
                                                                  int article, int k) {
  std::vector<std::pair<double, int>> ranked;
  for (int s = 0; s < belief.state_count(article); ++s) {
    const double log_p = belief.log_probability(article, s);
    if (std::isfinite(log_p)) ranked.emplace_back(log_p, s);
  }
  const size_t count = std::min(ranked.size(), size_t(std::max(k, 0)));
  std::partial_sort(ranked.begin(), ranked.begin() + std::ptrdiff_t(count), ranked.end(),
                    std::greater<>());
  std::vector<std::pair<double, plan::GraspState>> out;
  for (size_t r = 0; r < count; ++r) {
    const estimate::GraspState g = belief.grasp_state(article, ranked[r].second);
    out.push_back({ranked[r].first, {g.first_vertex, g.second_vertex}});
  }
  return out;
}

// The joint log-probability of `state` of `article`; a state the belief does not hold (never,
// as plan() picks the estimate from it) counts as likely as the article's likeliest.
double log_probability_of(const estimate::Belief& belief, int article, plan::GraspState state) {
  double likeliest = -std::numeric_limits<double>::infinity();
  for (int s = 0; s < belief.state_count(article); ++s) {
    const estimate::GraspState g = belief.grasp_state(article, s);
    if (g.first_vertex == state.left && g.second_vertex == state.right)
      return belief.log_probability(article, s);
    likeliest = std::max(likeliest, belief.log_probability(article, s));
  }
  return likeliest;
}

double percent(double x) {
  return std::round(x * 1000) / 10;
}

}  // namespace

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
  const estimate::Belief* belief = nullptr;
  double estimate_log_p = 0;
  if (index == 0 && estimator_ &&
      estimator_->belief().phase() == estimate::GraspPhase::two_grippers &&
      article_index < estimator_->belief().article_count()) {
    belief = &estimator_->belief();
    estimate_log_p = log_probability_of(*belief, article_index, step.from);
  }
  const auto belief_penalty = [&](double log_p) {
    return options.belief_penalty_per_nat * std::max(0.0, estimate_log_p - log_p);
  };
  if (belief) {
    for (const auto& [log_p, g] : likeliest_states(*belief, article_index, options.belief_states)) {
      also.push_back({g, belief_penalty(log_p)});
      pairs.emplace_back(g.left, g.right);
    }
  }
  const size_t likeliest = also.size();
  // And every other live state: the belief's likeliest 60 lie within a few nats of the estimate,
  // the truth of the twenty-sixth session's demos 5–8 nats down. Each is simulated at this
  // separation once (the cache keeps it under tables_dir; the two-point view's bucket holds them
  // all when the view was held this far apart), a silhouette each after that.
  std::vector<std::pair<double, plan::GraspState>> live;
  if (belief && options.cached_states) {
    for (int s = 0; s < belief->state_count(article_index); ++s) {
      const double log_p = belief->log_probability(article_index, s);
      if (!std::isfinite(log_p)) continue;
      const estimate::GraspState g = belief->grasp_state(article_index, s);
      live.push_back({log_p, {g.first_vertex, g.second_vertex}});
      pairs.emplace_back(g.first_vertex, g.second_vertex);
    }
  }
  const auto [bucket, simulated] = fill_pair_cache(*article, pairs, laid.separation_m, ctx);
  for (const auto& [log_p, g] : live) {
    const auto hang = cache_->find(*article, g.left, g.right, bucket);
    if (hang && hang->status == sim::SolveStatus::optimal)
      also.push_back({g, belief_penalty(log_p)});
  }
  ctx.check_in();
  const plan::HangOf hang_of = [&](plan::GraspState s) -> std::optional<Eigen::Matrix3Xd> {
    const auto hang = cache_->find(*article, s.left, s.right, bucket);
    if (!hang || hang->status != sim::SolveStatus::optimal) return std::nullopt;
    return hang->positions_m.cast<double>();
  };
  auto match = plan::match_laid_state(
      camera, planning_->robot_at_table.table, planner_config_.lay_down, laid, step.from,
      planning_->geodesic_m, planning_->garment->mesh.triangles, mask, hang_of, options, exclude,
      also, [&ctx] { ctx.check_in(); });
  if (!match) {
    ctx.progress(cat("laid state: ", match.error().message, "; the estimate's layout is used"));
    return std::nullopt;
  }
  const plan::LaidStateCandidate& best = match->best();
  const bool moved = best.state != step.from;
  ctx.progress(cat("laid state: (", step.from.left, ", ", step.from.right, ")'s layout covers ",
                   percent(match->estimate_overlap),
                   "% of the seen garment's and its own (intersection over union), ",
                   match->candidates.size(), " states laid (the neighbourhood, the belief's ",
                   likeliest, " likeliest",
                   also.size() > likeliest ? " and every other live state" : "", "; ", simulated,
                   " simulated ", std::round(bucket * cache_->bucket_width_m() * 100), " cm apart)",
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
            {"belief_states", likeliest},
            {"cached_states", also.size() - likeliest},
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

std::optional<GarmentRunSteps::OtherArticleLayout> GarmentRunSteps::match_other_articles(
    const plan::PlanStep& step, const plan::LaidDown& laid, double planned_score,
    const vision::PinholeCamera& camera, const cv::Mat1b& mask,
    std::span<const vision::MaskRegion> exclude, StepContext& ctx, nlohmann::json& record) {
  const plan::LaidStateMatchOptions& options = planner_config_.laid_match;
  int planned_index = -1;
  if (options.other_articles == 0 || options.belief_states == 0 || !estimator_ ||
      !planned_candidate(&planned_index)) {
    return std::nullopt;
  }
  const estimate::Belief& belief = estimator_->belief();
  if (belief.phase() != estimate::GraspPhase::two_grippers ||
      planned_index >= belief.article_count()) {
    return std::nullopt;
  }
  // Charged from the identified article's likeliest state where the estimate is less likely (a
  // taut spread can plan from a state the belief gave 7e-4, 2026-12-24 demo): another article
  // wins on its outline, not on a start the belief doubted.
  double reference_log_p = log_probability_of(belief, planned_index, step.from);
  for (const auto& [log_p, likeliest] : likeliest_states(belief, planned_index, 1))
    reference_log_p = std::max(reference_log_p, log_p);
  const std::vector<double> marginal = belief.article_marginal();
  std::vector<int> others;
  for (int a = 0; a < belief.article_count() && size_t(a) < candidates_.size(); ++a) {
    const estimate::CandidateArticle& c = candidates_[size_t(a)];
    if (a != planned_index && marginal[size_t(a)] > 0 && c.model && c.garment) others.push_back(a);
  }
  std::stable_sort(others.begin(), others.end(),
                   [&](int a, int b) { return marginal[size_t(a)] > marginal[size_t(b)]; });
  if (others.size() > size_t(options.other_articles)) others.resize(size_t(options.other_articles));

  std::optional<OtherArticleLayout> best;
  nlohmann::json tried = nlohmann::json::array();
  for (const int a : others) {
    const estimate::CandidateArticle& article = candidates_[size_t(a)];
    std::vector<plan::PriorState> states;
    std::vector<std::pair<int, int>> pairs;
    for (const auto& [log_p, g] : likeliest_states(belief, a, options.belief_states)) {
      states.push_back(
          {g, options.belief_penalty_per_nat * std::max(0.0, reference_log_p - log_p)});
      pairs.emplace_back(g.left, g.right);
    }
    const auto [bucket, simulated] = fill_pair_cache(article, pairs, laid.separation_m, ctx);
    const plan::HangOf hang_of = [&](plan::GraspState s) -> std::optional<Eigen::Matrix3Xd> {
      const auto hang = cache_->find(article, s.left, s.right, bucket);
      if (!hang || hang->status != sim::SolveStatus::optimal) return std::nullopt;
      return hang->positions_m.cast<double>();
    };
    const std::vector<plan::LaidStateCandidate> laid_states = plan::lay_states_as_planned(
        camera, planning_->robot_at_table.table, planner_config_.lay_down, laid,
        article.vertex_count(), article.garment->mesh.triangles, mask, hang_of, states, exclude);
    nlohmann::json entry = {{"article", article.id},
                            {"marginal", marginal[size_t(a)]},
                            {"states", laid_states.size()},
                            {"simulated", simulated}};
    if (laid_states.empty()) {
      ctx.progress(cat("laid state: none of ", article.id, "'s ", states.size(),
                       " likeliest states could be laid down as the garment was"));
      tried.push_back(std::move(entry));
      continue;
    }
    const plan::LaidStateCandidate& top = laid_states.front();
    ctx.progress(cat("laid state: ", article.id,
                     " (p = ", std::round(marginal[size_t(a)] * 1000) / 1000, "): (",
                     top.state.left, ", ", top.state.right, ") covers ", percent(top.overlap),
                     "% (penalty ", std::round(top.penalty * 1000) / 1000, "), the best of ",
                     laid_states.size(), " of its states laid"));
    entry["best"] = {top.state.left, top.state.right};
    entry["best_overlap"] = std::round(top.overlap * 1e4) / 1e4;
    entry["best_penalty"] = std::round(top.penalty * 1e4) / 1e4;
    tried.push_back(std::move(entry));
    if (!best || top.score > best->laid.score) best = OtherArticleLayout{a, top};
  }
  record["other_articles"] = std::move(tried);
  if (!best || best->laid.score <= planned_score + options.other_article_margin)
    return std::nullopt;
  return best;
}

std::optional<plan::GraspState> GarmentRunSteps::plan_for_other_article(
    const OtherArticleLayout& other, size_t index, const vision::PinholeCamera& camera,
    std::span<const vision::MaskRegion> exclude, StepContext& ctx, nlohmann::json& record) {
  const estimate::CandidateArticle& article = candidates_.at(size_t(other.article));
  ctx.progress(cat("laid state: ", article.id, "'s (", other.laid.state.left, ", ",
                   other.laid.state.right, ") covers the seen garment better than ",
                   planning_->article_id, "'s states: planning for ", article.id));
  record["article"] = {{"from", planning_->article_id}, {"to", article.id}};
  ctx.check_in();
  auto planning =
      prepare_article_planning(article, robot_, planner_config_, config_.tables_dir,
                               ctx.solver_pool(), [&](size_t done, size_t total) {
                                 ctx.check_in();
                                 ctx.progress(cat("laid state: pair table of ", article.id, ": ",
                                                  done, "/", total, " pairs"));
                               });
  if (!planning) {
    ctx.progress(cat("laid state: ", planning.error().message, "; planning for ",
                     planning_->article_id, " still"));
    record["article"]["error"] = planning.error().message;
    return std::nullopt;
  }
  std::unique_ptr<ArticlePlanning> identified = std::exchange(planning_, std::move(*planning));
  auto replanned = plan_from_laid(other.laid, camera, exclude, ctx, record);
  if (!replanned) {
    planning_ = std::move(identified);
    ctx.progress(cat("laid state: planning for ", planning_->article_id, " still"));
    return std::nullopt;
  }
  const plan::GraspState next = replanned->steps.front().to;
  replace_rest_of_plan(index, other.laid.state, std::move(*replanned));
  return next;
}

}  // namespace unfurl::daemon
