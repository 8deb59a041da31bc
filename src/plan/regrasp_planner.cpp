#include "unfurl/plan/regrasp_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <tuple>

#include "unfurl/core/strings.hpp"

namespace unfurl::plan {

namespace {

constexpr int kMaxSearches = 16;
constexpr double kInf = std::numeric_limits<double>::infinity();

size_t pair_number(int a, int b, int n) {
  const int i = std::min(a, b), j = std::max(a, b);
  return size_t(i) * size_t(2 * n - i - 1) / 2 + size_t(j - i - 1);
}

std::string point_text(const Eigen::Vector3d& p) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "(%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
  return buffer;
}

}  // namespace

const char* to_string(NoPlanReason reason) {
  switch (reason) {
    case NoPlanReason::none:
      return "none";
    case NoPlanReason::invalid_request:
      return "invalid request";
    case NoPlanReason::start_not_simulated:
      return "start pair not simulated";
    case NoPlanReason::start_cannot_be_laid:
      return "start cannot be laid down";
    case NoPlanReason::goal_never_graspable:
      return "desired vertex never graspable";
    case NoPlanReason::goal_unreachable:
      return "desired vertex graspable only where the arm cannot reach";
    case NoPlanReason::goal_never_together:
      return "desired vertices never graspable together";
    case NoPlanReason::verification_failed:
      return "every plan failed its exact reach check";
  }
  return "?";
}

// What the search saw of the two desired vertices, for the explanation when it finds no path.
struct RegraspPlanner::GoalDiagnostics {
  std::array<int, 2> vertex{};
  size_t configurations = 0;                     // expanded states with a laid-down configuration
  std::array<size_t, 2> graspable{};             // ... in which vertex[k] was graspable
  std::array<size_t, 2> on_table{};              // ... graspable and on the table
  std::array<std::array<size_t, 2>, 2> reach{};  // [k][side]: ... and reachable by that arm
  std::array<std::array<std::string, 2>, 2> refusal;  // [k][side]: the first refusal seen
  size_t not_layable = 0;  // states reached that the arms cannot lay down
};

RegraspPlanner::RegraspPlanner(const Eigen::MatrixXd& geodesic_m, const sim::PairTable& pairs,
                               const robot::RobotModel& robot, const PlannerConfig& config)
    : geodesic_m_(geodesic_m),
      pairs_(pairs),
      robot_(robot),
      config_(config),
      vertex_count_(pairs.vertex_count),
      checker_(geodesic_m, config.graspable) {
  assert(geodesic_m.rows() == vertex_count_ && geodesic_m.cols() == vertex_count_);
  const size_t count = sim::pair_count(vertex_count_);
  record_of_pair_.assign(count, -1);
  for (size_t k = 0; k < pairs.records.size(); ++k) {
    const auto& r = pairs.records[k];
    if (r.status != sim::SolveStatus::optimal || r.first < 0 || r.second >= vertex_count_ ||
        r.first >= r.second || r.positions_m.size() != size_t(3 * vertex_count_)) {
      continue;
    }
    record_of_pair_[pair_number(r.first, r.second, vertex_count_)] = static_cast<int>(k);
  }
  graspable_done_.assign(count, 0);
  graspable_.resize(count);
}

void RegraspPlanner::set_vertex_names(const std::map<std::string, int>& landmarks) {
  names_.clear();
  for (const auto& [name, vertex] : landmarks) names_[vertex] = name;
}

std::string RegraspPlanner::vertex_label(int vertex) const {
  const auto it = names_.find(vertex);
  return it == names_.end() ? cat("vertex ", vertex)
                            : cat("vertex ", vertex, " (", it->second, ")");
}

Status RegraspPlanner::use_held_hang(sim::PairRecord held) {
  if (held.first > held.second) std::swap(held.first, held.second);
  if (held.status != sim::SolveStatus::optimal || held.first < 0 || held.second >= vertex_count_ ||
      held.first == held.second || held.positions_m.size() != size_t(3 * vertex_count_)) {
    return Error{cat("plan: the held hang of (", held.first, ", ", held.second,
                     ") is not an optimal hang of two distinct vertices of ", vertex_count_)};
  }
  // The pair held before goes back to its pair-table hang, so its caches go too.
  if (held_) forget_pair(held_->first, held_->second);
  forget_pair(held.first, held.second);
  held_ = std::move(held);
  return {};
}

void RegraspPlanner::forget_pair(int a, int b) {
  graspable_done_[pair_number(a, b, vertex_count_)] = 0;
  graspable_[pair_number(a, b, vertex_count_)].clear();
  for (const auto& [l, r] : {std::pair{a, b}, std::pair{b, a}}) {
    const uint64_t key = state_key({l, r});
    motion_cache_.erase(key);
    side_drags_.erase(key);
  }
}

Status RegraspPlanner::use_laid_start(GraspState state, LaidDown laid,
                                      std::span<const uint8_t> locatable) {
  if (!state.is_pair_of(vertex_count_)) {
    return Error{cat("plan: the laid start (", state.left, ", ", state.right,
                     ") is not two distinct vertices of ", vertex_count_)};
  }
  if (laid.positions_m.cols() != vertex_count_ || laid.on_table.size() != size_t(vertex_count_)) {
    return Error{cat("plan: the laid start (", state.left, ", ", state.right, ") has ",
                     laid.positions_m.cols(), " vertices, the article ", vertex_count_)};
  }
  if (!locatable.empty() && locatable.size() != size_t(vertex_count_)) {
    return Error{cat("plan: the laid start (", state.left, ", ", state.right, ") has ",
                     locatable.size(), " locatable flags, the article ", vertex_count_,
                     " vertices")};
  }
  LaidStart start{state, std::move(laid), {}};
  const auto& flags = checker_.graspable(start.laid.positions_m);
  for (int v = 0; v < vertex_count_; ++v) {
    if (flags[size_t(v)] && (locatable.empty() || locatable[size_t(v)])) {
      start.graspable.push_back(v);
    }
  }
  laid_start_ = std::move(start);
  return {};
}

const sim::PairRecord* RegraspPlanner::record(int a, int b) const {
  if (a == b) return nullptr;
  if (held_ && std::min(a, b) == held_->first && std::max(a, b) == held_->second) return &*held_;
  const int k = record_of_pair_[pair_number(a, b, vertex_count_)];
  return k < 0 ? nullptr : &pairs_.records[size_t(k)];
}

Result<LaidDown> RegraspPlanner::laid_down(GraspState state) {
  if (!state.is_pair_of(vertex_count_)) {
    return Error{cat("plan: grasp state (", state.left, ", ", state.right, ") is not a pair of ",
                     "distinct vertices of ", vertex_count_)};
  }
  if (is_laid_start(state)) return laid_start_->laid;
  const sim::PairRecord* r = record(state.left, state.right);
  if (!r) {
    return Error{
        cat("plan: the pair table has no optimal hang for (", state.left, ", ", state.right, ")")};
  }
  LayDownWay way = LayDownWay::draw_back;
  if (config_.grasp.check_reach) {
    if (const Result<LayDownMotion>& motion = lay_down_motion(state); motion) way = motion->way;
  }
  if (way == LayDownWay::side_drag) {
    const uint64_t key = state_key(state);
    if (auto it = side_drags_.find(key); it != side_drags_.end()) return it->second;
  }
  return lay_down(r->positions_m, state.left, state.right, robot_.table, config_.lay_down, way);
}

double RegraspPlanner::grasp_base_lateral_m(const LaidDown& laid) const {
  if (laid.way == LayDownWay::draw_back) return robot_.base_lateral_m;
  double sum_y = 0;
  int count = 0;
  for (Eigen::Index v = 0; v < laid.positions_m.cols(); ++v) {
    if (!laid.on_table[size_t(v)]) continue;
    sum_y += laid.positions_m(1, v);
    ++count;
  }
  const double middle = count ? sum_y / count : 0.0;
  const double rounded =
      std::round((middle - robot_.base_in_world.translation().y()) / 0.05) * 0.05;
  return std::clamp(rounded, robot_.base_lateral_limits_m[0], robot_.base_lateral_limits_m[1]);
}

const std::vector<int>* RegraspPlanner::graspable(int a, int b) {
  const sim::PairRecord* r = record(a, b);
  if (!r) return nullptr;
  const size_t number = pair_number(a, b, vertex_count_);
  if (!graspable_done_[number]) {
    // Lay-down is a rigid motion of the hang (lay_down.hpp), so the hang itself is tested.
    const Eigen::Matrix3Xd hanging =
        Eigen::Map<const Eigen::Matrix3Xf>(r->positions_m.data(), 3, vertex_count_).cast<double>();
    const auto& flags = checker_.graspable(hanging);
    auto& out = graspable_[number];
    for (int v = 0; v < vertex_count_; ++v) {
      if (flags[size_t(v)]) out.push_back(v);
    }
    graspable_done_[number] = 1;
  }
  return &graspable_[number];
}

GraspTarget RegraspPlanner::target(const LaidDown& laid, int vertex, robot::Side side,
                                   const robot::ArmJoints* other_arm_q) const {
  GraspTarget out;
  out.vertex = vertex;
  out.table_point_m = laid.positions_m.col(vertex);
  out.base_lateral_m = grasp_base_lateral_m(laid);
  const double yaw =
      side == robot::Side::left ? config_.grasp.left_yaw_rad : config_.grasp.right_yaw_rad;
  out.pose = robot::grasp_pose_from_above(
      out.table_point_m + Eigen::Vector3d(0, 0, config_.grasp.height_above_table_m), yaw);
  if (config_.grasp.check_reach) {
    out.reach = robot::check_reach(robot_.with_base_at(robot_.base_travel_m, out.base_lateral_m),
                                   side, out.pose, other_arm_q);
  } else {
    out.reach.reachable = true;
    out.reach.failure = robot::ReachFailure::none;
    out.reach.joint_limit_margin_rad = std::numbers::pi;
    out.reach.reason = "reach not checked (grasp.check_reach: false)";
  }
  return out;
}

const RegraspPlanner::CellReach& RegraspPlanner::cell_reach(robot::Side side,
                                                            const Eigen::Vector3d& point_m,
                                                            double base_lateral_m) {
  static const CellReach unchecked{true, std::numbers::pi, robot::ReachFailure::none, ""};
  if (!config_.grasp.check_reach) return unchecked;
  const double grid = config_.grasp.reach_grid_m;
  Eigen::Vector3d at = point_m;
  uint64_t key = 0;
  if (grid > 0) {
    // Cells are indexed from −2²⁶ cells so the key's fields stay non-negative; the base's
    // sideways place (a multiple of 5 cm, grasp_base_lateral_m) takes 8 bits.
    const int64_t ix = static_cast<int64_t>(std::floor(point_m.x() / grid)) + (int64_t(1) << 26);
    const int64_t iy = static_cast<int64_t>(std::floor(point_m.y() / grid)) + (int64_t(1) << 26);
    const int64_t il = std::lround(base_lateral_m / 0.05) + 128;
    key = (uint64_t(side == robot::Side::right) << 63) | (uint64_t(il & 0xff) << 54) |
          (uint64_t(ix & ((1 << 27) - 1)) << 27) | uint64_t(iy & ((1 << 27) - 1));
    if (const auto it = reach_cache_.find(key); it != reach_cache_.end()) return it->second;
    at.x() = (std::floor(point_m.x() / grid) + 0.5) * grid;
    at.y() = (std::floor(point_m.y() / grid) + 0.5) * grid;
  }
  const double yaw =
      side == robot::Side::left ? config_.grasp.left_yaw_rad : config_.grasp.right_yaw_rad;
  const auto answer =
      robot::check_reach(robot_.with_base_at(robot_.base_travel_m, base_lateral_m), side,
                         robot::grasp_pose_from_above(
                             at + Eigen::Vector3d(0, 0, config_.grasp.height_above_table_m), yaw),
                         nullptr);
  CellReach cell{answer.reachable, answer.joint_limit_margin_rad, answer.failure, answer.reason};
  if (grid > 0) return reach_cache_.emplace(key, std::move(cell)).first->second;
  exact_scratch_ = std::move(cell);
  return exact_scratch_;
}

double RegraspPlanner::margin_cost(double margin_rad) const {
  const auto& cost = config_.cost;
  if (cost.reach_margin_weight == 0) return 0;
  return cost.reach_margin_weight *
         std::max(0.0, 1.0 - margin_rad / cost.reach_margin_reference_rad);
}

std::optional<std::vector<GraspState>> RegraspPlanner::search(GraspState start,
                                                              std::array<int, 2> desired,
                                                              PlanOutcome& outcome) {
  const int n = vertex_count_;
  const size_t states = size_t(n) * size_t(n);
  const auto index = [n](int l, int r) { return size_t(l) * size_t(n) + size_t(r); };
  const auto is_goal = [&](int l, int r) {
    return (l == desired[0] && r == desired[1]) || (l == desired[1] && r == desired[0]);
  };
  const double step = config_.cost.per_regrasp;
  std::vector<double> best(states, kInf);
  std::vector<int32_t> parent(states, -1);
  std::vector<uint8_t> closed(states, 0);
  using Entry = std::tuple<double, double, size_t>;  // f, h, state
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const size_t start_index = index(start.left, start.right);
  best[start_index] = 0;
  open.emplace(step, step, start_index);

  GoalDiagnostics seen;
  seen.vertex = desired;
  std::vector<Candidate> left, right;
  const robot::Side sides[2] = {robot::Side::left, robot::Side::right};
  while (!open.empty()) {
    const auto [f, h, u] = open.top();
    open.pop();
    if (closed[u]) continue;
    closed[u] = 1;
    const int ul = int(u / size_t(n)), ur = int(u % size_t(n));
    if (is_goal(ul, ur)) {
      std::vector<GraspState> path;
      for (int64_t v = int64_t(u); v >= 0; v = parent[size_t(v)]) {
        path.push_back({int(size_t(v) / size_t(n)), int(size_t(v) % size_t(n))});
      }
      std::reverse(path.begin(), path.end());
      return path;
    }
    auto laid = laid_down({ul, ur});
    if (!laid) continue;
    const bool already_laid = is_laid_start({ul, ur});
    if (config_.grasp.check_reach && !already_laid) {
      const Result<LayDownMotion>& motion = lay_down_motion({ul, ur});
      if (!motion) {
        if (u == start_index) {
          outcome.reason = NoPlanReason::start_cannot_be_laid;
          outcome.explanation = cat("the hang of (", vertex_label(ul), ", ", vertex_label(ur),
                                    ") cannot be laid down: ", motion.error().message);
          return std::nullopt;
        }
        ++seen.not_layable;
        continue;
      }
    }
    ++outcome.states_expanded;
    ++seen.configurations;
    const std::vector<int>& graspable_ids =
        already_laid ? laid_start_->graspable : *graspable(ul, ur);
    const double grasp_lateral = grasp_base_lateral_m(*laid);
    left.clear();
    right.clear();
    for (const int v : graspable_ids) {
      const int k = v == desired[0] ? 0 : v == desired[1] ? 1 : -1;
      if (k >= 0) ++seen.graspable[size_t(k)];
      if (!laid->on_table[size_t(v)]) continue;
      if (k >= 0) ++seen.on_table[size_t(k)];
      const Eigen::Vector3d point = laid->positions_m.col(v);
      for (int side = 0; side < 2; ++side) {
        const CellReach& cell = cell_reach(sides[side], point, grasp_lateral);
        const bool refused_exactly =
            !forbidden_targets_.empty() &&
            forbidden_targets_.count((uint64_t(u) * 2 + uint64_t(side)) * uint64_t(n) +
                                     uint64_t(v));
        if (cell.reachable && !refused_exactly) {
          (side == 0 ? left : right).push_back({v, margin_cost(cell.margin_rad)});
          if (k >= 0) ++seen.reach[size_t(k)][size_t(side)];
        } else if (k >= 0 && seen.refusal[size_t(k)][size_t(side)].empty()) {
          seen.refusal[size_t(k)][size_t(side)] =
              cat("laid at ", point_text(point), " from (", ul, ", ", ur, "): ", cell.reason);
        }
      }
    }
    const Eigen::Vector3d table_left = robot_.table.pose.linear().col(1);
    const bool crossing_allowed = config_.grasp.allow_crossed_arms;
    const double min_separation_squared =
        config_.grasp.min_separation_m * config_.grasp.min_separation_m;
    for (const Candidate& s : left) {
      const double s_left = laid->positions_m.col(s.vertex).dot(table_left);
      for (const Candidate& t : right) {
        if (s.vertex == t.vertex) continue;
        if (!crossing_allowed && s_left < laid->positions_m.col(t.vertex).dot(table_left)) continue;
        if ((laid->positions_m.col(s.vertex) - laid->positions_m.col(t.vertex)).squaredNorm() <
            min_separation_squared) {
          continue;
        }
        const size_t v = index(s.vertex, t.vertex);
        if (closed[v]) continue;
        const bool goal = is_goal(s.vertex, t.vertex);
        // A state the table cannot lay down leads nowhere unless it is the goal.
        if (!goal && !record(s.vertex, t.vertex)) continue;
        const double g = best[u] + step + s.cost + t.cost;
        if (g >= best[v]) continue;
        if (!forbidden_edges_.empty() && forbidden_edges_.count(uint64_t(u) * states + v)) continue;
        best[v] = g;
        parent[v] = int32_t(u);
        const double hv = goal ? 0 : step;
        open.emplace(g + hv, hv, v);
      }
    }
  }

  // No path: say why, from what the search saw of the desired vertices.
  const auto cover =
      cat(" in any of the ", seen.configurations, " laid-down configurations reachable from (",
          start.left, ", ", start.right, ")",
          seen.not_layable
              ? cat(" (", seen.not_layable, " more states reached the arms cannot lay down)")
              : std::string());
  for (int k = 0; k < 2; ++k) {
    if (seen.graspable[size_t(k)] == 0) {
      outcome.reason = NoPlanReason::goal_never_graspable;
      outcome.explanation =
          cat(vertex_label(desired[size_t(k)]), " is not graspable", cover, " (d1 ",
              config_.graspable.geodesic_m, " m, d2 ", config_.graspable.euclidean_m, " m)");
      return std::nullopt;
    }
  }
  // Order (a on the left, b on the right) needs a reached by the left arm and b by the right.
  std::string missing;
  bool some_order = false;
  for (const auto& [a, b] : {std::pair{0, 1}, std::pair{1, 0}}) {
    const bool left_ok = seen.reach[size_t(a)][0] > 0, right_ok = seen.reach[size_t(b)][1] > 0;
    if (left_ok && right_ok) {
      some_order = true;
      continue;
    }
    for (const auto& [k, side] : {std::pair{a, 0}, std::pair{b, 1}}) {
      if (seen.reach[size_t(k)][size_t(side)] > 0) continue;
      const std::string label = vertex_label(desired[size_t(k)]);
      const std::string arm = side == 0 ? "left" : "right";
      if (missing.find(label + " by the " + arm) != std::string::npos) continue;
      missing += cat(missing.empty() ? "" : "; ", label, " by the ", arm, " arm: graspable in ",
                     seen.graspable[size_t(k)], " configurations, on the table in ",
                     seen.on_table[size_t(k)], ", reachable in none",
                     seen.refusal[size_t(k)][size_t(side)].empty()
                         ? std::string()
                         : ", e.g. " + seen.refusal[size_t(k)][size_t(side)]);
    }
  }
  if (!some_order) {
    outcome.reason = NoPlanReason::goal_unreachable;
    outcome.explanation =
        cat("the desired pair (", vertex_label(desired[0]), ", ", vertex_label(desired[1]),
            ") cannot be grasped in either gripper ", "order", cover, ": ", missing);
    return std::nullopt;
  }
  outcome.reason = NoPlanReason::goal_never_together;
  outcome.explanation =
      cat(vertex_label(desired[0]), " and ", vertex_label(desired[1]),
          " are each graspable and reachable, but never both in one configuration",
          config_.grasp.allow_crossed_arms ? "" : " without crossing the arms",
          cat(" at least ", config_.grasp.min_separation_m, " m apart"), cover);
  return std::nullopt;
}

const Result<LayDownMotion>& RegraspPlanner::lay_down_motion(GraspState state) {
  const uint64_t key = state_key(state);
  auto it = motion_cache_.find(key);
  if (it != motion_cache_.end()) return it->second;
  const sim::PairRecord* r = state.left == state.right ? nullptr : record(state.left, state.right);
  if (!r) {
    return motion_cache_
        .emplace(key, Error{cat("plan: the pair table has no optimal hang for (", state.left, ", ",
                                state.right, ")")})
        .first->second;
  }
  auto laid = lay_down(r->positions_m, state.left, state.right, robot_.table, config_.lay_down);
  Result<LayDownMotion> motion = laid ? plan_lay_down_motion(robot_, *laid, config_.motion)
                                      : Result<LayDownMotion>(laid.error());
  const double geodesic = geodesic_m_(state.left, state.right);
  const double tautness = geodesic > 0 ? r->separation_m / geodesic : 0.0;
  if (!motion && tautness < config_.lay_down.side_drag_min_tautness) {
    motion = Error{cat(motion.error().message, "; too slack for the side drag: held ",
                       r->separation_m, " m apart, ", tautness, " of the ", geodesic,
                       " m between the points (lay_down.side_drag_min_tautness ",
                       config_.lay_down.side_drag_min_tautness, ")")};
  } else if (!motion) {
    const Eigen::Matrix3Xd hanging =
        Eigen::Map<const Eigen::Matrix3Xf>(r->positions_m.data(), 3, vertex_count_).cast<double>();
    if (auto side = plan_side_drag(robot_, hanging, state.left, state.right, config_.lay_down,
                                   config_.motion)) {
      side_drags_.emplace(key, std::move(side->laid));
      motion = std::move(side->motion);
    } else {
      motion = Error{cat(motion.error().message, "; ", side.error().message)};
    }
  }
  return motion_cache_.emplace(key, std::move(motion)).first->second;
}

std::optional<size_t> RegraspPlanner::verify(const std::vector<GraspState>& path, Plan& plan) {
  plan.steps.clear();
  plan.cost = 0;
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    PlanStep step;
    step.from = path[k];
    step.to = path[k + 1];
    const auto laid = laid_down(step.from);
    if (!laid) return k;  // the search only expands states it can lay down
    if (config_.grasp.check_reach && !is_laid_start(step.from)) {
      const Result<LayDownMotion>& motion = lay_down_motion(step.from);
      if (!motion) return k;  // nor states the arms cannot lay down
      step.lay_down = *motion;
    }
    step.left = target(*laid, step.to.left, robot::Side::left);
    step.right = target(*laid, step.to.right, robot::Side::right,
                        step.left.reach.reachable ? &step.left.reach.q : nullptr);
    step.cost = config_.cost.per_regrasp + margin_cost(step.left.reach.joint_limit_margin_rad) +
                margin_cost(step.right.reach.joint_limit_margin_rad);
    const bool ok = step.left.reach.reachable && step.right.reach.reachable;
    plan.cost += step.cost;
    plan.steps.push_back(std::move(step));
    if (!ok) return k;
  }
  return std::nullopt;
}

PlanOutcome RegraspPlanner::plan(GraspState start, std::array<int, 2> desired) {
  PlanOutcome outcome;
  const int n = vertex_count_;
  const auto valid = [n](int v) { return v >= 0 && v < n; };
  if (!valid(start.left) || !valid(start.right) || start.left == start.right ||
      !valid(desired[0]) || !valid(desired[1]) || desired[0] == desired[1]) {
    outcome.reason = NoPlanReason::invalid_request;
    outcome.explanation =
        cat("start (", start.left, ", ", start.right, ") and desired (", desired[0], ", ",
            desired[1], ") must each be two distinct vertices of ", n);
    return outcome;
  }
  if ((start.left == desired[0] && start.right == desired[1]) ||
      (start.left == desired[1] && start.right == desired[0])) {
    outcome.plan = Plan{};
    return outcome;
  }
  if (!record(start.left, start.right) && !is_laid_start(start)) {
    outcome.reason = NoPlanReason::start_not_simulated;
    outcome.explanation = cat("the pair table has no optimal hang for the start (",
                              vertex_label(start.left), ", ", vertex_label(start.right), ")");
    return outcome;
  }
  forbidden_edges_.clear();
  forbidden_targets_.clear();
  const size_t states = size_t(n) * size_t(n);
  std::string last_failure;
  for (int attempt = 0; attempt < kMaxSearches; ++attempt) {
    ++outcome.searches;
    auto path = search(start, desired, outcome);
    if (!path) {
      if (attempt > 0) {
        outcome.explanation += cat(" (after ", attempt, " plans failed their exact reach check; ",
                                   "the last: ", last_failure, ")");
      }
      return outcome;
    }
    Plan plan;
    const auto failed = verify(*path, plan);
    if (!failed) {
      outcome.plan = std::move(plan);
      outcome.reason = NoPlanReason::none;
      return outcome;
    }
    const PlanStep& bad = plan.steps[*failed];
    last_failure =
        cat("(", bad.from.left, ", ", bad.from.right, ") → (", bad.to.left, ", ", bad.to.right,
            "): ", bad.left.reach.reachable ? bad.right.reach.reason : bad.left.reach.reason);
    const uint64_t from = uint64_t(bad.from.left) * uint64_t(n) + uint64_t(bad.from.right);
    if (!bad.left.reach.reachable ||
        bad.right.reach.failure != robot::ReachFailure::collides_with_other_arm) {
      // One arm cannot take that vertex from this lay-down whatever the other does.
      const bool left_failed = !bad.left.reach.reachable;
      forbidden_targets_.insert((from * 2 + (left_failed ? 0 : 1)) * uint64_t(n) +
                                uint64_t(left_failed ? bad.to.left : bad.to.right));
    } else {
      forbidden_edges_.insert(from * states + uint64_t(bad.to.left) * n + uint64_t(bad.to.right));
    }
  }
  outcome.reason = NoPlanReason::verification_failed;
  outcome.explanation =
      cat(kMaxSearches, " plans failed their exact reach check; the last: ", last_failure);
  return outcome;
}

}  // namespace unfurl::plan
