// The regrasp planner (§VI, Algorithm 1, with reach) on the simulated small towel (0.25 × 0.40 m)
// and the PR2 of firmware-config/pr2.yaml.
#include "unfurl/plan/regrasp_planner.hpp"

#include <gtest/gtest.h>

#include <deque>

#include "test_articles.hpp"
#include "test_meshes.hpp"
#include "unfurl/sim/cloth_model.hpp"
#include "unfurl/sim/ipm_solver.hpp"

namespace unfurl::plan {
namespace {

using testing::pr2;
using testing::require;
using testing::small_towel;

PlannerConfig shipped_config() {
  return require(load_planner_config(testing::source_dir() + "/firmware-config/planner.yaml"));
}

struct Towel {
  const testing::SimulatedArticle& article = small_towel();
  int top_left = article.landmark("top_left"), top_right = article.landmark("top_right");
  int bottom_left = article.landmark("bottom_left"),
      bottom_right = article.landmark("bottom_right");
};

RegraspPlanner make_planner(const robot::RobotModel& robot, const PlannerConfig& config,
                            const sim::PairTable* pairs = nullptr) {
  const auto& article = small_towel();
  RegraspPlanner planner(article.geodesic_m, pairs ? *pairs : article.pairs, robot, config);
  planner.set_vertex_names(article.garment.landmarks);
  return planner;
}

// pr2 with no wrist pitch to draw back at: every lay-down is a side drag.
RegraspPlanner planner_without_draw_back() {
  PlannerConfig config = shipped_config();
  config.motion.pitches_rad.clear();
  return make_planner(pr2(), config);
}

// Every step starts where the last ended, grasps vertices graspable and on the table in the
// laid-down configuration it starts from, at their laid-down points, and the last ends at the goal.
void expect_valid_plan(RegraspPlanner& planner, const Plan& plan, GraspState start,
                       std::array<int, 2> desired, bool reach_checked) {
  GraspState at = start;
  double cost = 0;
  for (const PlanStep& step : plan.steps) {
    EXPECT_EQ(step.from, at);
    const auto laid = require(planner.laid_down(step.from));
    const auto* graspable = planner.graspable(step.from.left, step.from.right);
    ASSERT_NE(graspable, nullptr);
    for (const GraspTarget* target : {&step.left, &step.right}) {
      EXPECT_TRUE(std::binary_search(graspable->begin(), graspable->end(), target->vertex));
      EXPECT_TRUE(laid.on_table[size_t(target->vertex)]);
      EXPECT_TRUE(target->table_point_m.isApprox(laid.positions_m.col(target->vertex)));
      EXPECT_TRUE(target->reach.reachable) << target->reach.reason;
      if (reach_checked) {
        EXPECT_EQ(target->reach.failure, robot::ReachFailure::none);
      }
    }
    EXPECT_EQ(step.left.vertex, step.to.left);
    EXPECT_EQ(step.right.vertex, step.to.right);
    cost += step.cost;
    at = step.to;
  }
  EXPECT_TRUE((at == GraspState{desired[0], desired[1]}) ||
              (at == GraspState{desired[1], desired[0]}));
  EXPECT_NEAR(plan.cost, cost, 1e-9);
}

PlannerConfig without_reach() {
  PlannerConfig config = shipped_config();
  config.grasp.check_reach = false;
  return config;
}

TEST(RegraspPlanner, HeldByOneLongSideTheOtherSideIsOneRegraspAway) {
  const Towel towel;
  auto planner = make_planner(pr2(), shipped_config());
  const GraspState start{towel.top_left, towel.bottom_left};
  const std::array goal{towel.top_right, towel.bottom_right};
  const auto outcome = planner.plan(start, goal);
  ASSERT_TRUE(outcome.ok()) << outcome.explanation;
  ASSERT_EQ(outcome.plan->steps.size(), 1u);
  expect_valid_plan(planner, *outcome.plan, start, goal, true);
  // Laid down, the free side lies a towel's width (0.25 m) beyond the grippers' line, which is
  // near_edge_margin_m in from the table's near edge (x = 0.40).
  const auto& step = outcome.plan->steps[0];
  const double grippers_x = 0.40 + shipped_config().lay_down.near_edge_margin_m;
  EXPECT_NEAR(step.left.table_point_m.x(), grippers_x + 0.25, 0.03);
  EXPECT_NEAR(step.right.table_point_m.x(), grippers_x + 0.25, 0.03);
  EXPECT_NEAR(step.left.table_point_m.z(), pr2().table_top_z_m(), 1e-9);
  EXPECT_NEAR(step.left.pose.translation().z(), pr2().table_top_z_m() + 0.005, 1e-9);
}

// A robot that cannot draw back (no wrist pitch to try it at) lays the towel down by the side
// drag: held by its left long side, the free side lies 0.25 m nearer the table's left edge, and
// the arms grasp it with the base moved sideways to the laid towel's middle.
TEST(RegraspPlanner, WhereTheArmsCannotDrawBackTheySideDragAndGraspWithTheBaseMoved) {
  const Towel towel;
  auto planner = planner_without_draw_back();
  const GraspState start{towel.top_left, towel.bottom_left};
  const std::array goal{towel.top_right, towel.bottom_right};
  const auto outcome = planner.plan(start, goal);
  ASSERT_TRUE(outcome.ok()) << outcome.explanation;
  // Laid so, the free side's far corner is 0.82 m out, past what the arms reach from above: two
  // steps (the first to the free side's near half).
  EXPECT_EQ(outcome.plan->steps.size(), 2u);
  expect_valid_plan(planner, *outcome.plan, start, goal, true);
  const LaidDown laid = require(planner.laid_down(start));
  EXPECT_EQ(laid.way, LayDownWay::side_drag);
  // The free side 5 cm in from the left edge (y = 0.60), the grippers' line 0.25 m farther in.
  EXPECT_NEAR(laid.positions_m(1, towel.top_right), 0.55, 0.01);
  EXPECT_NEAR(laid.left_gripper_m.y(), 0.55 - 0.25, 0.02);  // stretched to σ: 0.262 m
  for (const PlanStep& step : outcome.plan->steps) {
    EXPECT_EQ(step.lay_down.way, LayDownWay::side_drag);
    const LaidDown from = require(planner.laid_down(step.from));
    for (const GraspTarget* target : {&step.left, &step.right}) {
      // The base at the laid towel's middle, the reach checked there.
      EXPECT_EQ(target->base_lateral_m, planner.grasp_base_lateral_m(from));
      EXPECT_GT(target->base_lateral_m, 0.2);
      const robot::RobotModel moved = pr2().with_base_at(0.0, target->base_lateral_m);
      EXPECT_LT((moved
                     .tool_pose(target == &step.left ? robot::Side::left : robot::Side::right,
                                target->reach.q)
                     .translation() -
                 target->pose.translation())
                    .norm(),
                2e-3);
    }
  }
}

// The towel's hang by `held`, the grippers `separation_m` apart, as a pair record.
sim::PairRecord simulated_hang(const Towel& towel, GraspState held, double separation_m) {
  const auto model = require(sim::ClothModel::create(towel.article.garment.mesh, 1.03, "towel"));
  sim::IpmSolver solver(model);
  sim::PairRecord record = sim::simulate_pair(solver, held.left, held.right, separation_m);
  EXPECT_EQ(record.status, sim::SolveStatus::optimal);
  return record;
}

// The start as the robot holds it (closer than the pair table's separation rule spreads it) is
// what the first lay-down lays; a record that is not an optimal hang of this article is refused.
TEST(RegraspPlanner, TheStartIsLaidDownAsItIsHeld) {
  const Towel towel;
  auto planner = make_planner(pr2(), shipped_config());
  const GraspState start{towel.top_left, towel.bottom_left};
  const double table_separation = require(planner.laid_down(start)).separation_m;
  const sim::PairRecord held = simulated_hang(towel, start, 0.20);

  sim::PairRecord broken = held;
  broken.positions_m.pop_back();
  EXPECT_FALSE(planner.use_held_hang(broken));
  EXPECT_FALSE(planner.held_hang().has_value());
  ASSERT_TRUE(planner.use_held_hang(held));
  ASSERT_TRUE(planner.held_hang().has_value());
  EXPECT_NEAR(planner.held_hang()->separation_m, 0.20, 1e-6);
  EXPECT_GT(table_separation, 0.3);
  const LaidDown laid = require(planner.laid_down(start));
  EXPECT_NEAR(laid.separation_m, 0.20, 1e-6);
  const auto& motion = planner.lay_down_motion(start);
  ASSERT_TRUE(motion) << motion.error().message;
  EXPECT_NEAR(
      (motion->waypoints.front().left.translation() - motion->waypoints.front().right.translation())
          .norm(),
      0.20, 2e-3);
  const auto outcome = planner.plan(start, {towel.top_right, towel.bottom_right});
  ASSERT_TRUE(outcome.ok()) << outcome.explanation;
  expect_valid_plan(planner, *outcome.plan, start, {towel.top_right, towel.bottom_right}, true);
}

// The side drag lays only hangs taut enough (lay_down.side_drag_min_tautness): held 0.08 m apart,
// a fifth of the 0.40 m between them, the towel's long side is refused by a robot that cannot
// draw back.
TEST(RegraspPlanner, ASlackHangIsNotSideDragged) {
  const Towel towel;
  auto planner = planner_without_draw_back();
  const GraspState start{towel.top_left, towel.bottom_left};
  ASSERT_TRUE(planner.lay_down_motion(start));  // the pair table's, taut
  ASSERT_TRUE(planner.use_held_hang(simulated_hang(towel, start, 0.08)));
  const auto& motion = planner.lay_down_motion(start);
  ASSERT_FALSE(motion);
  EXPECT_NE(motion.error().message.find("too slack for the side drag"), std::string::npos)
      << motion.error().message;
  const auto outcome = planner.plan(start, {towel.top_right, towel.bottom_right});
  EXPECT_EQ(outcome.reason, NoPlanReason::start_cannot_be_laid);
}

TEST(RegraspPlanner, AStateThatIsTheGoalNeedsNoStepInEitherOrder) {
  const Towel towel;
  auto planner = make_planner(pr2(), shipped_config());
  for (const GraspState start :
       {GraspState{towel.top_left, towel.top_right}, GraspState{towel.top_right, towel.top_left}}) {
    const auto outcome = planner.plan(start, {towel.top_left, towel.top_right});
    ASSERT_TRUE(outcome.ok()) << outcome.explanation;
    EXPECT_TRUE(outcome.plan->steps.empty());
    EXPECT_EQ(outcome.plan->cost, 0);
    EXPECT_EQ(outcome.states_expanded, 0u);
  }
}

// Held by the top corners and drawn back with the grippers' line 5 cm in from the near edge, the
// bottom corners are laid 0.45 m out (x ≈ 0.85), past what the arms reach from above: the
// paper's planner would send the robot there in one step; ours goes round. (At the shipped
// margin, 8 cm, this hang is too deep to draw back and is side-dragged instead.)
TEST(RegraspPlanner, ReachFilteringReplacesAnUnreachableDirectStepByTwoReachableOnes) {
  const Towel towel;
  const GraspState start{towel.top_left, towel.top_right};
  const std::array goal{towel.bottom_left, towel.bottom_right};
  const auto at_5cm = [](PlannerConfig config) {
    config.lay_down.near_edge_margin_m = 0.05;
    return config;
  };

  auto paper = make_planner(pr2(), at_5cm(without_reach()));
  const auto direct = paper.plan(start, goal);
  ASSERT_TRUE(direct.ok()) << direct.explanation;
  ASSERT_EQ(direct.plan->steps.size(), 1u);
  expect_valid_plan(paper, *direct.plan, start, goal, false);
  const auto& step = direct.plan->steps[0];
  EXPECT_GT(step.left.table_point_m.x(), 0.8);
  for (const auto& [target, side] :
       {std::pair{&step.left, robot::Side::left}, std::pair{&step.right, robot::Side::right}}) {
    const auto answer = robot::check_reach(pr2(), side, target->pose, nullptr);
    EXPECT_FALSE(answer.reachable) << robot::to_string(side);
  }

  auto planner = make_planner(pr2(), at_5cm(shipped_config()));
  const auto outcome = planner.plan(start, goal);
  ASSERT_TRUE(outcome.ok()) << outcome.explanation;
  EXPECT_EQ(outcome.plan->steps.size(), 2u);
  expect_valid_plan(planner, *outcome.plan, start, goal, true);
  for (const auto& s : outcome.plan->steps) {
    EXPECT_LT(s.left.table_point_m.x(), 0.8);
    EXPECT_LT(s.right.table_point_m.x(), 0.8);
  }
}

TEST(RegraspPlanner, TableOutOfReachIsExplainedNamingTheVerticesAndTheArms) {
  const Towel towel;
  robot::RobotModel far = pr2();
  far.table.pose.translation().x() += 1.0;  // near edge at x = 1.40
  const GraspState start{towel.top_left, towel.bottom_left};
  const std::array goal{towel.top_right, towel.bottom_right};

  auto unchecked = make_planner(far, without_reach());
  ASSERT_TRUE(unchecked.plan(start, goal).ok());  // graspable: only reach removes the step

  // The lay-down is what the arms cannot do first: its start is beyond the table's near edge.
  auto planner = make_planner(far, shipped_config());
  const auto outcome = planner.plan(start, goal);
  ASSERT_FALSE(outcome.ok());
  EXPECT_EQ(outcome.reason, NoPlanReason::start_cannot_be_laid);
  for (const char* needle : {"(top_left)", "(bottom_left)", "cannot be laid down", "m deep",
                             "left arm cannot reach", "beyond the arm's reach"}) {
    EXPECT_NE(outcome.explanation.find(needle), std::string::npos)
        << needle << " in: " << outcome.explanation;
  }
  EXPECT_EQ(outcome.states_expanded, 0u);
}

TEST(RegraspPlanner, EveryPlannedStepCarriesTheLayDownMotionOfItsState) {
  const Towel towel;
  auto planner = make_planner(pr2(), shipped_config());
  const GraspState start{towel.top_left, towel.bottom_left};
  const auto outcome = planner.plan(start, {towel.top_right, towel.bottom_right});
  ASSERT_TRUE(outcome.ok()) << outcome.explanation;
  ASSERT_FALSE(outcome.plan->steps.empty());
  for (const PlanStep& step : outcome.plan->steps) {
    const LaidDown laid = require(planner.laid_down(step.from));
    const auto& w = step.lay_down.waypoints;
    ASSERT_GE(w.size(), 4u);
    // It lets go where the lay-down model has the grippers.
    const LayDownWaypoint& release = w[w.size() - 2];
    ASSERT_EQ(release.kind, LayDownWaypoint::Kind::release);
    EXPECT_LT((release.left.translation() - laid.left_gripper_m).norm(), 0.03);
    EXPECT_LT((release.right.translation() - laid.right_gripper_m).norm(), 0.03);
  }
}

// The implicit graph, walked independently: breadth-first over ordered pairs, successors the
// ordered pairs of graspable on-table vertices of the laid-down configuration.
int bfs_steps(RegraspPlanner& planner, GraspState start, std::array<int, 2> goal) {
  const auto& article = small_towel();
  const int n = planner.vertex_count();
  std::vector<int> depth(size_t(n) * n, -1);
  std::deque<GraspState> queue{start};
  depth[size_t(start.left) * n + start.right] = 0;
  while (!queue.empty()) {
    const GraspState u = queue.front();
    queue.pop_front();
    const int d = depth[size_t(u.left) * n + u.right];
    if ((u == GraspState{goal[0], goal[1]}) || (u == GraspState{goal[1], goal[0]})) return d;
    const auto laid = planner.laid_down(u);
    if (!laid) continue;
    const auto ids =
        graspable_vertices(article.geodesic_m, laid->positions_m, planner.config().graspable);
    for (int s : ids) {
      for (int t : ids) {
        if (s == t || !laid->on_table[size_t(s)] || !laid->on_table[size_t(t)]) continue;
        int& seen = depth[size_t(s) * n + t];
        if (seen >= 0) continue;
        seen = d + 1;
        queue.push_back({s, t});
      }
    }
  }
  return -1;
}

TEST(RegraspPlanner, FindsAsFewStepsAsABreadthFirstWalkOfTheGraph) {
  const Towel towel;
  PlannerConfig config = without_reach();
  config.grasp.allow_crossed_arms = true;  // the paper's graph, as bfs_steps walks it
  auto planner = make_planner(pr2(), config);
  const int n = planner.vertex_count();
  int multi_step = 0;
  for (int k = 0; k < 12; ++k) {
    const GraspState start{(k * 7) % n, (k * 11 + 3) % n};
    if (start.left == start.right || !planner.laid_down(start).ok()) continue;
    const std::array goal{towel.top_left, towel.top_right};
    const int expected = bfs_steps(planner, start, goal);
    const auto outcome = planner.plan(start, goal);
    SCOPED_TRACE(::testing::Message() << "start " << start.left << "," << start.right);
    if (expected < 0) {
      EXPECT_FALSE(outcome.ok());
      continue;
    }
    ASSERT_TRUE(outcome.ok()) << outcome.explanation;
    EXPECT_EQ(int(outcome.plan->steps.size()), expected);
    expect_valid_plan(planner, *outcome.plan, start, goal, false);
    multi_step += expected > 1;
  }
  EXPECT_GT(multi_step, 0);
}

// Held by two outline vertices the towel's sheets hang on top of each other, so the interior
// vertex deepest inside them always has its back copy on it. (A grasp on an interior vertex pulls
// one sheet off the other and can make it graspable: the table here keeps only outline pairs.)
TEST(RegraspPlanner, AVertexDeepInsideTheTwoLayersIsNeverGraspable) {
  const Towel towel;
  const auto& garment = small_towel().garment;
  sim::PairTable outline_pairs = small_towel().pairs;
  std::erase_if(outline_pairs.records,
                [&](const sim::PairRecord& r) { return r.second >= garment.outline_vertex_count; });
  int deep = -1;
  double deepest = 0;
  for (int v = garment.outline_vertex_count; v < garment.mesh.vertex_count(); ++v) {
    const Eigen::Vector2d uv = garment.rest_uv_m.col(v);
    const double inside = std::min({0.125 - std::abs(uv.x()), uv.y(), 0.40 - uv.y()});
    if (inside > deepest) deepest = inside, deep = v;
  }
  ASSERT_GT(2 * deepest, shipped_config().graspable.geodesic_m);
  auto planner = make_planner(pr2(), without_reach(), &outline_pairs);
  const auto outcome = planner.plan({towel.top_left, towel.bottom_left}, {towel.top_right, deep});
  ASSERT_FALSE(outcome.ok());
  EXPECT_EQ(outcome.reason, NoPlanReason::goal_never_graspable);
  EXPECT_NE(outcome.explanation.find(::testing::PrintToString(deep)), std::string::npos)
      << outcome.explanation;
  EXPECT_GT(outcome.states_expanded, 50u);  // it looked everywhere it could go
}

// The small towel's pair table with `pair`'s hang marked infeasible.
sim::PairTable without_hang(GraspState pair) {
  sim::PairTable pairs = small_towel().pairs;
  for (auto& r : pairs.records) {
    if (r.first == std::min(pair.left, pair.right) && r.second == std::max(pair.left, pair.right)) {
      r.status = sim::SolveStatus::infeasible;
    }
  }
  return pairs;
}

TEST(RegraspPlanner, RefusesBadRequestsAndStartsWithoutASimulation) {
  const Towel towel;
  const sim::PairTable pairs = without_hang({towel.top_left, towel.bottom_left});
  auto planner = make_planner(pr2(), shipped_config(), &pairs);
  const auto unsimulated =
      planner.plan({towel.top_left, towel.bottom_left}, {towel.top_right, towel.bottom_right});
  EXPECT_EQ(unsimulated.reason, NoPlanReason::start_not_simulated);
  EXPECT_NE(unsimulated.explanation.find("top_left"), std::string::npos);
  const int n = planner.vertex_count();
  EXPECT_EQ(planner.plan({0, 0}, {1, 2}).reason, NoPlanReason::invalid_request);
  EXPECT_EQ(planner.plan({0, n}, {1, 2}).reason, NoPlanReason::invalid_request);
  EXPECT_EQ(planner.plan({0, 1}, {2, 2}).reason, NoPlanReason::invalid_request);
  EXPECT_EQ(planner.plan({-1, 1}, {2, 3}).reason, NoPlanReason::invalid_request);
}

// A start that already lies on the table where the laid-state match saw it (here the planner's
// own lay-down moved 4 cm farther out, and a pair table without its hang) is planned from there:
// its step grasps where that layout has the vertices and lays nothing down; later steps are laid
// as before. Bad layouts and states are refused.
TEST(RegraspPlanner, AStartAlreadyLaidIsPlannedFromWhereItLies) {
  const Towel towel;
  const GraspState start{towel.top_left, towel.bottom_left};
  const std::array goal{towel.top_right, towel.bottom_right};
  LaidDown seen = require(make_planner(pr2(), shipped_config()).laid_down(start));
  seen.positions_m.row(0).array() += 0.04;
  seen.left_gripper_m.x() += 0.04;
  seen.right_gripper_m.x() += 0.04;

  const sim::PairTable pairs = without_hang(start);
  auto planner = make_planner(pr2(), shipped_config(), &pairs);
  EXPECT_EQ(planner.plan(start, goal).reason, NoPlanReason::start_not_simulated);

  LaidDown short_one = seen;
  short_one.positions_m.conservativeResize(3, seen.positions_m.cols() - 1);
  short_one.on_table.pop_back();
  EXPECT_FALSE(planner.use_laid_start(start, short_one));
  EXPECT_FALSE(planner.use_laid_start({start.left, start.left}, seen));
  EXPECT_FALSE(planner.use_laid_start({start.left, planner.vertex_count()}, seen));
  ASSERT_TRUE(planner.use_laid_start(start, seen));

  const auto outcome = planner.plan(start, goal);
  ASSERT_TRUE(outcome.ok()) << outcome.explanation;
  ASSERT_FALSE(outcome.plan->steps.empty());
  const PlanStep& first = outcome.plan->steps.front();
  EXPECT_EQ(first.from, start);
  EXPECT_TRUE(first.lay_down.waypoints.empty());
  for (const GraspTarget* target : {&first.left, &first.right}) {
    EXPECT_TRUE(target->table_point_m.isApprox(seen.positions_m.col(target->vertex)));
    EXPECT_TRUE(target->reach.reachable) << target->reach.reason;
  }
  for (size_t k = 1; k < outcome.plan->steps.size(); ++k) {
    EXPECT_FALSE(outcome.plan->steps[k].lay_down.waypoints.empty());
  }
  const GraspState end = outcome.plan->steps.back().to;
  EXPECT_TRUE((end == GraspState{goal[0], goal[1]}) || (end == GraspState{goal[1], goal[0]}));
  // What the camera could not find on that layout is no first grasp: with the first step's
  // left vertex left out, the plan starts elsewhere.
  std::vector<uint8_t> locatable(size_t(planner.vertex_count()), 1);
  locatable[size_t(first.left.vertex)] = 0;
  EXPECT_FALSE(planner.use_laid_start(start, seen, std::span(locatable).first(3)));
  ASSERT_TRUE(planner.use_laid_start(start, seen, locatable));
  const auto narrowed = planner.plan(start, goal);
  ASSERT_TRUE(narrowed.ok()) << narrowed.explanation;
  ASSERT_FALSE(narrowed.plan->steps.empty());
  EXPECT_NE(narrowed.plan->steps.front().left.vertex, first.left.vertex);
  EXPECT_NE(narrowed.plan->steps.front().right.vertex, first.left.vertex);

  planner.forget_laid_start();
  EXPECT_EQ(planner.plan(start, goal).reason, NoPlanReason::start_not_simulated);
}

// By default the left arm never grasps right of the right arm; the same requests with crossing
// allowed do cross somewhere (the arms can reach across: the reach test alone allows it).
TEST(RegraspPlanner, ArmsDoNotCrossUnlessAllowed) {
  const Towel towel;
  const std::vector<std::pair<GraspState, std::array<int, 2>>> requests = {
      {{towel.top_left, towel.bottom_right}, {towel.top_right, towel.bottom_right}},
      {{towel.top_left, towel.bottom_right}, {towel.bottom_left, towel.bottom_right}},
      {{towel.top_left, towel.bottom_left}, {towel.bottom_left, towel.bottom_right}},
      {{towel.top_left, towel.top_right}, {towel.bottom_left, towel.bottom_right}},
      {{towel.top_left, towel.top_right}, {towel.top_right, towel.bottom_right}}};
  PlannerConfig crossing = shipped_config();
  crossing.grasp.allow_crossed_arms = true;
  int crossed = 0;
  for (const PlannerConfig& config : {shipped_config(), crossing}) {
    auto planner = make_planner(pr2(), config);
    for (const auto& [start, goal] : requests) {
      const auto outcome = planner.plan(start, goal);
      ASSERT_TRUE(outcome.ok()) << outcome.explanation;
      expect_valid_plan(planner, *outcome.plan, start, goal, true);
      for (const auto& step : outcome.plan->steps) {
        const bool crosses = step.left.table_point_m.y() < step.right.table_point_m.y();
        EXPECT_TRUE(config.grasp.allow_crossed_arms || !crosses);
        crossed += crosses;
      }
    }
  }
  EXPECT_GT(crossed, 0);
}

// Reach is searched on 1 cm cells and the plan re-checked exactly, the right arm against the
// left one: what fails there (a cell centre reachable, its point not; the arms colliding) is
// removed and the search repeated. From every outline pair to the top corners, the plans found
// pass the exact check, and some needed a second search.
TEST(RegraspPlanner, PlansSurviveTheirExactCheckAfterRemovingWhatFailed) {
  const Towel towel;
  auto planner = make_planner(pr2(), shipped_config());
  const int outline = small_towel().garment.outline_vertex_count;
  const std::array goal{towel.top_left, towel.top_right};
  int planned = 0, researched = 0;
  for (int a = 0; a < outline; a += 2) {
    for (int b = 1; b < outline; b += 3) {
      if (a == b) continue;
      SCOPED_TRACE(::testing::Message() << "start " << a << "," << b);
      const auto outcome = planner.plan({a, b}, goal);
      EXPECT_NE(outcome.reason, NoPlanReason::verification_failed) << outcome.explanation;
      if (!outcome.ok()) continue;
      expect_valid_plan(planner, *outcome.plan, {a, b}, goal, true);
      ++planned;
      researched += outcome.searches > 1;
    }
  }
  EXPECT_GT(planned, 40);
  EXPECT_GT(researched, 0);
}

// With a reach-margin weight the plan's steps cost more than one each, and every step's cost is
// what its grasps' exact margins say.
TEST(RegraspPlanner, ReachMarginCostsAddToTheSteps) {
  const Towel towel;
  PlannerConfig config = shipped_config();
  config.cost.reach_margin_weight = 0.5;
  config.cost.reach_margin_reference_rad = 1.0;
  auto planner = make_planner(pr2(), config);
  const GraspState start{towel.top_left, towel.top_right};
  const std::array goal{towel.bottom_left, towel.bottom_right};
  const auto outcome = planner.plan(start, goal);
  ASSERT_TRUE(outcome.ok()) << outcome.explanation;
  expect_valid_plan(planner, *outcome.plan, start, goal, true);
  for (const auto& step : outcome.plan->steps) {
    const auto cost = [](double margin) { return 0.5 * std::max(0.0, 1.0 - margin); };
    EXPECT_NEAR(step.cost,
                1.0 + cost(step.left.reach.joint_limit_margin_rad) +
                    cost(step.right.reach.joint_limit_margin_rad),
                1e-12);
  }
  EXPECT_GT(outcome.plan->cost, double(outcome.plan->steps.size()));
}

}  // namespace
}  // namespace unfurl::plan
