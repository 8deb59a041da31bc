// The regrasp planner's parameters, loaded from firmware-config/planner.yaml (the file documents
// every field, its unit and its range). Every failure is an Error naming file:line, the field and
// the value, e.g. "planner.yaml:7: graspable.euclidean_threshold_m: must be positive, got -0.04".
#pragma once

#include <string>

#include "unfurl/core/result.hpp"
#include "unfurl/plan/graspable.hpp"
#include "unfurl/plan/lay_down.hpp"
#include "unfurl/plan/lay_down_motion.hpp"

namespace unfurl::plan {

struct GraspParameters {
  double height_above_table_m = 0.005;  // the tool point above the laid-down vertex
  double left_yaw_rad = 0.0;            // closing direction of a from-above grasp (reach.hpp)
  double right_yaw_rad = 0.0;
  bool check_reach = true;  // false: every on-table graspable vertex is taken as reachable
  // false: the left arm's grasp may not lie right of the right arm's (along the table's y), so
  // the arms never cross over the table to grasp.
  bool allow_crossed_arms = false;
  // The two grasps of a pair at least this far apart on the table: the palms (capsules of 4.5 cm
  // radius in pr2.yaml) of two grippers closer than ~0.1 m collide, which the per-arm reach test
  // cannot see (only the plan's exact check, with both arms, does).
  double min_separation_m = 0.12;
  // Reach answers are cached on a grid of this pitch over the table, evaluated at the cell
  // centre (0: every point exactly). The plan's own grasps are re-checked exactly.
  double reach_grid_m = 0.01;
};

struct CostParameters {
  double per_regrasp = 1.0;  // every lay-down-and-regrasp step
  // Added per grasp: weight · max(0, 1 − joint_limit_margin / reference), i.e. up to `weight`
  // for a grasp at a joint limit and nothing for one with at least `reference` to spare.
  double reach_margin_weight = 0.0;
  double reach_margin_reference_rad = 0.3;
};

// Which state was laid down (laid_state_match.hpp).
struct LaidStateMatchOptions {
  // Each held vertex is replaced by itself and up to max_neighbours of its geodesically nearest
  // vertices within neighbourhood_m: (max_neighbours + 1)² states at most.
  double neighbourhood_m = 0.15;
  int max_neighbours = 24;
  // Score = overlap − offset_penalty_per_m × (d(left, left′) + d(right, right′)).
  double offset_penalty_per_m = 0.25;
  // unfurld's first lay-down (its estimate is the belief's): also the belief_states likeliest
  // states of the article, each scored overlap − belief_penalty_per_nat × max(0, log p(estimate)
  // − log p(state)) (or the neighbourhood's penalty when that is smaller). Later lay-downs have
  // no belief (the held pair is what the table regrasp took).
  int belief_states = 60;
  double belief_penalty_per_nat = 0.02;
  // There also, beyond the likeliest, every other live state of the article, charged as the
  // belief's are: a search of the whole article for a silhouette each (~0.5 ms) and, the first
  // time the pair simulation cache meets the lay-down's separation, a simulation each on the
  // solver pool. The belief's 60 likeliest t-shirt states lie within a few nats of the estimate,
  // what the world held 5–8 nats down (README, twenty-sixth session). Off, only belief_states and
  // the neighbourhood are laid.
  bool cached_states = true;
  // There also, the belief_states likeliest states of each of the other_articles likeliest other
  // articles, charged as the belief's are (per nat below the joint probability of the estimate or
  // the identified article's likeliest state, the more likely of the two): when
  // one covers the seen garment better than the identified article's best by more than
  // other_article_margin, unfurld plans for that article from it.
  int other_articles = 2;
  double other_article_margin = 0.05;
};

struct PlannerConfig {
  GraspabilityThresholds graspable;
  LayDownPlacement lay_down;
  // Not read from planner.yaml: unfurld sets motion.hang_base_travel_m from its own hang section.
  LayDownMotionOptions motion;
  GraspParameters grasp;
  CostParameters cost;
  // Which state was laid down (laid_state_match.hpp): unfurld looks for it among the
  // estimate's neighbours before it locates the next grasps; off, the estimate is taken as laid.
  bool match_laid_state = true;
  LaidStateMatchOptions laid_match;
};

Result<PlannerConfig> load_planner_config(const std::string& path);
// Parses a document; `source` names it in every message.
Result<PlannerConfig> parse_planner_config(const std::string& yaml_text, const std::string& source);

}  // namespace unfurl::plan
