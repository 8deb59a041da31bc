# Regrasp planner parameters (§VI of the paper; loaded by unfurl::plan::load_planner_config).
# Metres and radians. Every field is required; an unknown field, a missing one or a value out of
# its range is refused with file:line, the field and the value.

format: unfurl-planner-1

# Algorithm 2: vertex s is graspable when no vertex farther than geodesic_threshold_m (d1) from
# it on the surface lies closer than euclidean_threshold_m (d2) to it in space. The paper gives
# no values. d2 is about half the vertex spacing of a ~300-triangle garment mesh (6-8 cm), so a
# layer folded over s almost always has a vertex within d2 of it; d1 is about two edges, so the
# vertices around s on its own layer never count against it. Ranges: each in [0.001, 10] m and
# d2 <= d1 (on a flat sheet the two distances agree, so d2 > d1 would make flat cloth ungraspable).
graspable:
  geodesic_threshold_m: 0.15
  euclidean_threshold_m: 0.04

# Where the garment is laid (plan/lay_down.hpp): the hanging shape is laid flat with the grippers'
# line near_edge_margin_m in from the table's near edge ([0, 1] m) and their midpoint
# lateral_offset_m left of the table's centre line ([-1, 1] m); what hung lowest lies farthest
# from the robot.
# A hang too deep to draw back is laid by the side drag (over the table's left edge) only when
# it is taut: the grippers' separation at least side_drag_min_tautness ([0, 1]) of the geodesic
# distance between the held points. Measured in the world (tests/plan/side_drag_world_test.cpp):
# a t-shirt by its shoulders at 0.98 landed 2.9 cm from the model at the median; the hand towel
# by its top corners at 0.58, 51 cm while its layout lay near the near edge, 8.0 cm since it
# moved clear of it; by (38, 4) at 0.71, 7.1 cm. 0.9 until the twenty-second session, when it
# refused e2e towel seed 72's hang backed off to 0.16 m where the cloth went taut at 0.19 m
# (0.63 of the model's 0.25 m between the points); 0.55 until the twenty-third session, when
# the 2026-12-24 demo's hangs held at 0.32 and 0.52 could not be laid at all. Slacker hangs, clear
# of the near edge, land as near the model: the t-shirt by its shoulders at 0.31–0.54 within
# 5.2–9.6 cm at the median, the towel by its top corners at 0.32–0.46 within 5.1–8.2 cm.
# 0.3 until the twenty-fourth session, when unfurld began its plan from the lowest pair (the
# paper's two-point view, hang.second_grasp: lowest_point) held 0.30 m apart: the towel by
# opposite corners at 0.29 landed whole, 8.3 cm from the model at the median, the t-shirt by a
# hem corner and a cuff at 0.34, 7.2 cm.
# The margin is 0.08 m: at 0.05 the infant pants laid by their cuffs slid off the near edge
# (e2e seeds 18 and 19: gone from the table before the next grasp); it costs the draw back 3 cm
# of the hang depth it reaches.
lay_down:
  near_edge_margin_m: 0.08
  lateral_offset_m: 0.0
  side_drag_min_tautness: 0.25

# The grasps of the next pair, from above (robot/reach.hpp grasp_pose_from_above): the tool point
# height_above_table_m ([0, 0.05] m) over the laid-down vertex, closing along the yaw
# ([-pi, pi], 0 = along the robot's x). The left arm takes the pair's first vertex, the right arm
# its second. check_reach: false plans as the paper did, without the arms. allow_crossed_arms:
# false keeps the left arm's grasp left of (or level with) the right arm's. min_separation_m
# ([0, 1] m): the two grasps at least this far apart (two palms closer than ~0.1 m collide, which
# the per-arm reach test cannot see). reach_grid_m
# ([0, 0.05] m, 0 = exact): reach answers are cached per cell of this pitch on the table and
# evaluated at the cell's centre; the plan's own grasps are re-checked at their exact points.
grasp:
  height_above_table_m: 0.005
  left_yaw_rad: 0.0
  right_yaw_rad: 0.0
  check_reach: true
  allow_crossed_arms: false
  min_separation_m: 0.12
  reach_grid_m: 0.01

# Edge costs of the graspability graph: per_regrasp (> 0) for every step, plus per grasp
# reach_margin_weight * max(0, 1 - joint_limit_margin / reach_margin_reference_rad) (weight in
# [0, 1e6], reference in [0.001, pi] rad): 0 plans the fewest steps, a positive weight prefers
# grasps away from the joint limits among them (or over an extra step if the weight exceeds
# per_regrasp).
cost:
  per_regrasp: 1.0
  reach_margin_weight: 0.0
  reach_margin_reference_rad: 0.3

# Which state was laid down (include/unfurl/plan/laid_state_match.hpp): before the next grasps
# are located on the laid garment, the states near the estimate — each held vertex and up to
# max_neighbours ([0, 64]) of its geodesically nearest vertices within neighbourhood_m
# ([0, 0.5] m) — are laid down as the robot laid it and scored by their silhouette's overlap
# (intersection over union) with the seen garment, less offset_penalty_per_m ([0, 100] /m) per
# metre of geodesic offset from the estimate; the best one's layout locates the next grasps.
# At unfurld's first lay-down, whose estimate is the belief's, also the belief_states
# ([0, 1000]) likeliest states of the article, less belief_penalty_per_nat ([0, 10]) per nat
# they are less likely than the estimate; with cached_states (true/false) also every other
# live state of the article, its hang simulated at the lay-down's separation once and kept
# under tables_dir, charged so (a whole-article search: README, twenty-sixth session). enabled: false
# takes the estimate as laid (the paper's Fig. 8). Not fitted: the penalties are first guesses
# (README, twentieth session).
# At the first lay-down also the belief_states likeliest states of each of the other_articles
# ([0, 20]) likeliest other articles are laid down so, charged belief_penalty_per_nat per nat
# below the identified article's likeliest state (or the estimate, if more likely); when
# the best of them covers the seen garment better than the identified article's best by more than
# other_article_margin ([0, 1]), unfurld plans for that article from it (the flat outline tells
# a t-shirt from a skirt or a towel where the hang did not: README, twenty-fifth session).
laid_match:
  enabled: true
  neighbourhood_m: 0.15
  max_neighbours: 24
  offset_penalty_per_m: 0.25
  belief_states: 60
  belief_penalty_per_nat: 0.02
  cached_states: true
  other_articles: 2
  other_article_margin: 0.05
