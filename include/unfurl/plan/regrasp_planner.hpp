// The regrasp planner of §VI (Algorithm 1) with reachability, which the paper lacked (§VII-C: 9
// of 30 runs failed on a grasp point the arms could not reach).
//
// Graph: a state is an ordered two-point grasp (left, right) = (p, q). Its configuration is the
// pair table's two-point hang of {p, q}, laid on the table (lay_down.hpp) with p on the left —
// drawn back where the arms can lay it so, else by the side drag (lay_down_motion.hpp, checked
// with check_reach); a state the arms cannot lay down either way has no successors, and a start
// that cannot be laid has no plan. The arms grasp a side-dragged configuration with the base
// moved sideways to its middle (GraspTarget::base_lateral_m). Its
// successors are the ordered pairs (s, t), s ≠ t, of vertices graspable (Algorithm 2) in that
// laid-down configuration, on the table, with s reachable by the left arm and t by the right one
// in a from-above grasp at their laid-down points (robot/reach.hpp; left arm for the pair's
// first vertex, right arm for its second, each checked against the table; unless
// grasp.allow_crossed_arms, s must not lie right of t on the table; s and t at least
// grasp.min_separation_m apart). The graph is never
// built: a state's successors are the product of its two candidate sets, made when the state is
// expanded. Graspable sets are cached per unordered pair (mirroring the hang does not change
// them), reach answers per table cell of `reach_grid_m` and arm.
//
// Search: A* with h = 0 at the goal and per_regrasp elsewhere (admissible and consistent, since
// every step costs at least per_regrasp), ties to the lower h, so a goal one step away is taken
// as soon as it is generated. Edge cost = per_regrasp + the reach-margin cost of both grasps
// (planner_config.hpp). The goal is the desired pair in either gripper order.
//
// Verification: the plan's own grasps are then checked at their exact points, the right arm also
// against the left arm at its solution (both grasp at once). What fails is removed from the
// graph — the vertex for that arm from that lay-down when one arm alone cannot take it (a cell
// centre reachable, its point not), the one step when the arms collide — and the search repeated
// (at most 16 times).
//
// Cost: O(N log N) per expanded state for its graspable set (cached) plus |L|·|R| relaxations;
// N² states at most. Threading: a planner is used by one thread at a time (its caches are not
// locked); the pair table, geodesics and robot model it refers to must outlive it.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "unfurl/plan/graspable.hpp"
#include "unfurl/plan/lay_down.hpp"
#include "unfurl/plan/lay_down_motion.hpp"
#include "unfurl/plan/planner_config.hpp"
#include "unfurl/robot/reach.hpp"
#include "unfurl/sim/tables.hpp"

namespace unfurl::plan {

// Vertex ids held by the left and the right gripper.
struct GraspState {
  int left = -1;
  int right = -1;
  bool operator==(const GraspState&) const = default;
  // Two distinct vertices of a mesh of `vertex_count`.
  bool is_pair_of(int vertex_count) const {
    return left >= 0 && left < vertex_count && right >= 0 && right < vertex_count && left != right;
  }
};

struct GraspTarget {
  int vertex = -1;
  Eigen::Vector3d table_point_m = Eigen::Vector3d::Zero();  // the laid-down vertex
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();   // from above, grasp.height over it
  // The exact reach answer at `pose` (reach.reachable is true when check_reach is off), with the
  // base `base_lateral_m` sideways at the table (robot::RobotModel::with_base_at).
  robot::ReachAnswer reach;
  double base_lateral_m = 0;
};

// One lay-down-and-regrasp: lay `from` down, open, grasp `to` at the two targets.
struct PlanStep {
  GraspState from, to;
  LayDownMotion lay_down;  // of `from` (empty when check_reach is off)
  GraspTarget left, right;
  double cost = 0;
};

struct Plan {
  std::vector<PlanStep> steps;  // empty when the start already is the goal
  double cost = 0;
};

enum class NoPlanReason {
  none,
  invalid_request,       // ids out of range, a gripper holding nothing, the same vertex twice
  start_not_simulated,   // the pair table has no optimal hang for the start pair
  start_cannot_be_laid,  // the arms cannot lay the start's hang down (lay_down_motion.hpp)
  goal_never_graspable,  // a desired vertex is graspable in no configuration reachable
  goal_unreachable,      // graspable, but only at places the needed arm cannot reach
  goal_never_together,   // each is graspable and reachable, never both in one configuration
  verification_failed,   // every plan found failed its exact reach check
};
const char* to_string(NoPlanReason reason);

struct PlanOutcome {
  std::optional<Plan> plan;
  NoPlanReason reason = NoPlanReason::none;
  std::string explanation;  // why there is no plan, naming the vertices, places and arms
  size_t states_expanded = 0;
  size_t searches = 0;  // 1 + the re-searches after a failed verification

  bool ok() const { return plan.has_value(); }
};

class RegraspPlanner {
 public:
  // `geodesic_m`: N×N (garment::geodesic_distances). `pairs`: the article's pair table (any
  // subset of pairs; only optimal records are used). All three must outlive the planner.
  RegraspPlanner(const Eigen::MatrixXd& geodesic_m, const sim::PairTable& pairs,
                 const robot::RobotModel& robot, const PlannerConfig& config);

  // Names used in explanations, e.g. the garment's landmarks ("vertex 3 (top_left)").
  void set_vertex_names(const std::map<std::string, int>& landmarks);
  // The hang of `held`'s pair as the robot holds it — simulated at the separation it was seen
  // at, not the pair table's — for that pair from now on (its lay-down, motion and graspable
  // set). The pair table's separation rule spreads a cuff-and-hem pair 0.86 m, beyond the side
  // drag; the two-point view holds it 0.30 m apart. An Error when the record is not an optimal
  // hang of two distinct vertices of this article.
  Status use_held_hang(sim::PairRecord held);
  // The hang use_held_hang gave, if any (to put back after trying another).
  const std::optional<sim::PairRecord>& held_hang() const { return held_; }
  // The start as it lies on the table: the laid-state match's layout of another state than the
  // one the robot meant to lay down (laid_state_match.hpp), already laid. plan() from `state`
  // then takes its first step's grasps on `laid` (graspable there: Algorithm 2 on its positions,
  // as on any lay-down, a rigid motion of its hang) and lays nothing down for it; other states
  // are as before. `locatable` (one flag per vertex, or empty: all), what the camera can find on
  // that layout (grasp_targets.hpp, locatable_vertices), narrows its graspable set. Replaces an
  // earlier one. An Error when `state` is not two distinct vertices of this article or `laid` or
  // `locatable` has another vertex count.
  Status use_laid_start(GraspState state, LaidDown laid, std::span<const uint8_t> locatable = {});
  // Back to laying every state down (a plan from the laid start keeps its targets).
  void forget_laid_start() { laid_start_.reset(); }

  PlanOutcome plan(GraspState start, std::array<int, 2> desired);

  int vertex_count() const { return vertex_count_; }
  const PlannerConfig& config() const { return config_; }
  // The laid-down configuration of an ordered state — drawn back, or side-dragged where only that
  // can be laid (with check_reach) — or an Error when its pair was not simulated.
  Result<LaidDown> laid_down(GraspState state);
  // Graspable vertex ids of the pair {a, b}'s configuration (ascending), cached; null when the
  // pair was not simulated.
  const std::vector<int>* graspable(int a, int b);
  // The lay-down motion of an ordered state (cached): the draw back's, else the side drag's, or
  // why the arms can make neither; an Error when its pair was not simulated.
  const Result<LayDownMotion>& lay_down_motion(GraspState state);
  // Where the base stands sideways to grasp from a laid-down configuration: where it stood for a
  // drawn-back one, at the middle of what lies on the table (to 5 cm, within the limits) for a
  // side-dragged one.
  double grasp_base_lateral_m(const LaidDown& laid) const;
  // The from-above grasp target of `vertex` in a laid-down configuration, checked exactly.
  GraspTarget target(const LaidDown& laid, int vertex, robot::Side side,
                     const robot::ArmJoints* other_arm_q = nullptr) const;

 private:
  struct CellReach {
    bool reachable = false;
    double margin_rad = 0;
    robot::ReachFailure failure = robot::ReachFailure::none;
    std::string reason;
  };
  struct Candidate {
    int vertex;
    double cost;
  };
  struct GoalDiagnostics;
  struct LaidStart {
    GraspState state;
    LaidDown laid;
    std::vector<int> graspable;
  };
  bool is_laid_start(GraspState state) const { return laid_start_ && laid_start_->state == state; }
  // The key of an ordered state in motion_cache_ and side_drags_.
  uint64_t state_key(GraspState s) const {
    return uint64_t(s.left) * uint64_t(vertex_count_) + uint64_t(s.right);
  }

  const sim::PairRecord* record(int a, int b) const;
  // Drops the pair's cached graspable set and lay-down motions (its hang changed).
  void forget_pair(int a, int b);
  const CellReach& cell_reach(robot::Side side, const Eigen::Vector3d& table_point_m,
                              double base_lateral_m);
  double margin_cost(double margin_rad) const;
  std::string vertex_label(int vertex) const;
  // One A* run; fills `outcome` with the reason when there is no path.
  std::optional<std::vector<GraspState>> search(GraspState start, std::array<int, 2> desired,
                                                PlanOutcome& outcome);
  // Exact targets of a path's steps; the index of the first failing step, if any.
  std::optional<size_t> verify(const std::vector<GraspState>& path, Plan& plan);

  const Eigen::MatrixXd& geodesic_m_;
  const sim::PairTable& pairs_;
  const robot::RobotModel& robot_;
  PlannerConfig config_;
  int vertex_count_ = 0;
  std::vector<int> record_of_pair_;      // pair number → index into pairs_.records, −1 if none
  std::optional<sim::PairRecord> held_;  // use_held_hang
  std::optional<LaidStart> laid_start_;  // use_laid_start
  std::vector<uint8_t> graspable_done_;
  std::vector<std::vector<int>> graspable_;  // per pair number
  GraspabilityChecker checker_;
  std::unordered_map<uint64_t, CellReach> reach_cache_;
  std::unordered_map<uint64_t, Result<LayDownMotion>> motion_cache_;  // per ordered state
  // The layouts of the side-dragged states in motion_cache_ (plan_side_drag: the placement
  // depends on what the arms can make).
  std::unordered_map<uint64_t, LaidDown> side_drags_;
  CellReach exact_scratch_;
  std::unordered_set<uint64_t> forbidden_edges_;    // (state, successor): the arms collide
  std::unordered_set<uint64_t> forbidden_targets_;  // (state, side, vertex): one arm cannot
  std::map<int, std::string> names_;
};

}  // namespace unfurl::plan
