// The lay-down step of §VI: "the robot drags the cloth onto the table in a way that preserves the
// configuration that was present when the cloth was held in the air under gravity. The friction
// force of the table on the cloth acts similarly to gravity."
//
// Placement (the paper leaves it open; ours, with its parameters in firmware-config/planner.yaml,
// section lay_down): the grippers lower the garment onto the table's near edge and draw back, so
// the hanging shape is laid flat with the grippers' line along the near edge and what hung lowest
// farthest from the robot. In the table top's frame (x away from the robot, y left, origin at
// the middle of the near edge on the top surface) a hanging point at depth d below the
// grippers' height and lateral offset a from the grippers' midpoint (positive towards the left
// gripper) lands at
//     x = near_edge_margin_m + d,  y = lateral_offset_m + a,  z = 0.
// A hang too deep for the arms to lay it down so (lay_down_motion.hpp) is laid by the side drag
// instead: held with the grippers' line along the table's x axis (the left gripper nearer the
// robot) beside the table's left edge, the base drives right and draws the cloth up over that
// edge, so what hung lowest lies nearest the left edge:
//     x = side_near_edge_margin_m + s/2 − a,  y = w/2 − side_edge_margin_m − (D − d),  z = 0,
// with s the grippers' separation, w the table's width and D the deepest point's depth, moved
// farther in x where cloth would otherwise lie past the near edge (side_cloth_near_edge_margin_m
// below). That is
// the draw-back layout turned by −90° about the vertical: the same shape, so the same graspable
// sets (Algorithm 2 looks only at distances), grasped elsewhere on the table.
// The out-of-plane coordinate of the hang is dropped: the table holds the cloth flat (the
// solver's two-point optima lie exactly in the grippers' vertical plane, solver.hpp, so for
// them this is a rigid motion and every distance of the hang is kept).
//
// The table is the robot model's box (firmware-config/pr2.yaml: its −x face is the near edge,
// its +z face the top), so a table moved in the config moves the laid garment with it.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/robot/robot_model.hpp"

namespace unfurl::plan {

enum class LayDownWay { draw_back, side_drag };
const char* to_string(LayDownWay way);

struct LayDownPlacement {
  double near_edge_margin_m = 0.05;  // draw back: from the near edge to the grippers' line
  double lateral_offset_m = 0.0;     // draw back: the grippers' midpoint left of the centre line
  // Side drag: from the near edge to the left gripper (small: the right one, a separation
  // farther, is at the arm's reach over the table) and from the left edge to what hung lowest.
  double side_near_edge_margin_m = 0.02;
  double side_edge_margin_m = 0.05;
  // Side drag: cloth that hung beyond the left gripper would lie past the near edge and pull the
  // garment off the table once let go (e2e t-shirt seed 2: (72, right cuff) 0.29 m apart, 31 of
  // 171 vertices before the near edge, found gone after the lay-down). The layout moves away
  // from the robot until the cloth is side_cloth_near_edge_margin_m in from the near edge, but
  // not so far that the right gripper lies more than side_far_gripper_max_m in (the right arm's
  // reach over the table: a 0.44 m separation at the 2 cm margin is the largest that reached).
  // 6 cm, past side_min_near_edge_clearance_m (3 cm until the twenty-third session).
  double side_cloth_near_edge_margin_m = 0.06;
  double side_far_gripper_max_m = 0.46;
  // Side drag: the left gripper at least this far in from the near edge, as far as
  // side_far_gripper_max_m leaves room. The world's cloth beside the grippers reaches farther
  // towards the robot than the model's planar hang: the hand towel held 0.15 m apart by two
  // points 8 cm below its top edge lay 20 cm past the left gripper (the model: under 5 cm), over
  // the near edge, and all of it slid off the table once let go (e2e towel seeds 71 and 72, and
  // tests/plan/side_drag_world_test.cpp).
  double side_near_gripper_min_m = 0.25;
  // Side drag (plan_side_drag): no layout whose model cloth lies less than this in from the near
  // edge (the left gripper's distance from it less the model's cloth beyond that gripper). The
  // world's hang reaches farther out there than the model's (seed 2's (vertex 89, left hem):
  // 26 cm past the left gripper against 10 cm; the towel by (41, 42): 20 cm against under 5),
  // and what lies over the near edge pulls the garment off the table after the release. In the
  // world (side_drag_world_test, e2e t-shirt seeds 2 and 3): with the model's cloth 3 cm in or
  // less, the towel by (92, 36), the t-shirt by its shoulders 0.20 m apart and by (89, left hem)
  // slid off whole; 6–12 cm in, the towel by its top corners and the t-shirt by its shoulders
  // 0.20–0.24 m apart stayed (156–171 of 171 vertices). Until the twenty-third session the
  // planner allowed at most 5 cm of cloth beyond the left gripper, wherever that was.
  double side_min_near_edge_clearance_m = 0.05;
  // Read by the planner (regrasp_planner.hpp): the side drag only for hangs whose grippers are
  // at least this fraction of the geodesic distance between the held points apart (planner.yaml
  // says what was measured).
  double side_drag_min_tautness = 0.25;
};

// The placement with no side_near_gripper_min_m: the side drag's layout only as far in as the
// model's cloth beyond the left gripper needs.
inline LayDownPlacement near_edge_side_drag(LayDownPlacement placement) {
  placement.side_near_gripper_min_m = 0;
  return placement;
}

struct LaidDown {
  LayDownWay way = LayDownWay::draw_back;
  Eigen::Matrix3Xd positions_m;  // robot (world) frame, on the table top, one column per vertex
  // 1 where the vertex lies on the table top (inside its extent); a vertex past the far or side
  // edges would hang off the table, so the lay-down assumption does not hold for it.
  std::vector<uint8_t> on_table;
  int off_table_count = 0;
  Eigen::Vector3d left_gripper_m = Eigen::Vector3d::Zero();  // where the grippers let go
  Eigen::Vector3d right_gripper_m = Eigen::Vector3d::Zero();
  // The hang laid: its deepest vertex below the grippers and the grippers' distance apart (the
  // lay-down motion holds the grippers so, lay_down_motion.hpp).
  double depth_m = 0;
  double separation_m = 0;
  // Side drag: how much nearer the robot than the left gripper the nearest cloth lies (0 when
  // none does; 0 for the draw back).
  double near_overhang_m = 0;
};

// Whether `point_m` (world frame) lies within the table's x/y extent, at any height: over its
// top, not past an edge, and at least `inset_m` inside every edge.
bool over_table_top(const robot::OrientedBox& table, const Eigen::Vector3d& point_m,
                    double inset_m = 0);
// How far `point_m` lies in from the table's near edge (its −x face), along the table's x axis.
double in_from_near_edge_m(const robot::OrientedBox& table, const Eigen::Vector3d& point_m);

// Lays down the configuration `hanging_m` (3×N, z up, any frame with z vertical) held by vertex
// `left_vertex` in the left gripper and `right_vertex` in the right one. The lateral axis is the
// direction from the right gripper to the left one, so a PairTable record (i at +y, j at −y)
// laid with (left, right) = (j, i) comes out mirrored, as the robot would lay it.
// Cloth above the grippers' height (the optimum of Σz may lift a few vertices between close
// grippers to let the rest hang lower; ~2 cm in the small towel's table) lands between the
// grippers' line and the near edge, or off the table when the margin is smaller.
// Errors: ids out of range or equal, non-finite positions, grippers closer than 1 mm or at
// heights more than 1 cm apart (not a two-point hang at equal height).
Result<LaidDown> lay_down(const Eigen::Matrix3Xd& hanging_m, int left_vertex, int right_vertex,
                          const robot::OrientedBox& table, const LayDownPlacement& placement,
                          LayDownWay way = LayDownWay::draw_back);

// The same from a PairTable record's vertex-major positions (3 × vertex_count floats).
Result<LaidDown> lay_down(const std::vector<float>& hanging_m, int left_vertex, int right_vertex,
                          const robot::OrientedBox& table, const LayDownPlacement& placement,
                          LayDownWay way = LayDownWay::draw_back);

}  // namespace unfurl::plan
