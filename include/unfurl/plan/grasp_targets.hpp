// Executing a step (§VI, Fig. 8): where are the next grasp points on the real, laid-down cloth?
// "We then simulate the minimum-energy configuration for the grasp state g_a and extract the
// predicted contour. ... We then align this predicted contour to the actual cloth contour using
// the dynamic time warping method ... find the two pixels in the predicted contour corresponding
// to points g_b^l and g_b^r. Next, we follow the alignment to get the corresponding pixels in the
// actual contour and determine the 3D coordinates."
//
// Here: the predicted contour is vision::predict_contour of the laid-down mesh (lay_down.hpp)
// seen by the head camera; the observed one is extract_contour of the segmented table frame,
// both closed and opened at the same place (the contour point nearest to where the left gripper
// let go, projected), so the anchored DTW (align/dtw.hpp) starts them together. A grasp vertex's
// predicted pixel is the predicted contour point nearest to its projection; the observed pixels
// aligned to that point (the middle one when the path holds it for several) is where it is seen;
// that pixel's ray meets the table plane at the 3D point (edge_point_m), and the grasp goes
// `inset_m` inside the outline from there (point_m), from above.
//
// The grasp vertices should lie on the garment's outline (the paper's desired and intermediate
// grasps do): a vertex inside the predicted outline is moved as its nearest contour point is
// (`inside_outline`, `vertex_to_contour_px`), and refused past `max_vertex_to_contour_px`.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <span>

#include "unfurl/align/contour_features.hpp"
#include "unfurl/align/dtw.hpp"
#include "unfurl/core/result.hpp"
#include "unfurl/plan/lay_down.hpp"
#include "unfurl/plan/planner_config.hpp"
#include "unfurl/plan/regrasp_planner.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/contour.hpp"
#include "unfurl/vision/mask_region.hpp"

namespace unfurl::plan {

struct GraspTargetOptions {
  int contour_points = 200;  // M of both contours
  // Position weighs less than for hanging contours (align's defaults, 1/10/50): a laid garment's
  // usual error is a shift or turn of the whole outline, which position features charge along the
  // whole contour and so pull the alignment off the corners; shape (tangent, curvature) is what
  // finds them. With 1/10/50 the corners of a towel turned 5° and shifted 2.8 cm were found
  // 3.6 cm off, with 0.3/10/50 within 6 mm (M = 100 or 200; grasp_targets_test, two of its cases
  // — the third case was not used to choose). To be refitted on world frames.
  align::FeatureWeights weights{0.3, 10.0, 50.0};
  align::DtwOptions dtw;
  // A grasp vertex whose projection lies within on_contour_px of the predicted contour is found
  // on the observed contour (the alignment's pixels); one farther inside, up to
  // max_vertex_to_contour_px, is carried by the displacement of its nearest contour point (a
  // corner hidden under the rest of the outline, as an infant's pants' waist corner laid between
  // its legs was, 15 px inside); a deeper one is refused.
  double on_contour_px = 6;
  double max_vertex_to_contour_px = 25;
  // The grasp goes this far inside the outline, across it from the contour point (the side the
  // observed mask is on): jaws closed on the very edge catch cloth only when the edge vertex lies
  // within their 1–1.5 cm half-width, and a silhouette's edge pixel is a few mm off the cloth
  // (in the world, 2 cm from the edge closed on nothing; 0 = at the contour point).
  double inset_m = 0.012;
  // The laid cloth's visible surface lies this far above the table top (the world's cloth: its
  // vertex spheres' centres, 1.1–1.3 cm for the test garments, more where it lies folded): the
  // observed pixels are back-projected to that height, the grasp goes to the table below. The
  // head sees the table obliquely, ~50° from the vertical, so on the table plane itself every
  // point came out ~1.5 cm beyond the cloth, away from the head (2026-12-24's demo: the jaws
  // closed on nothing with the nearest cloth 4–5 cm off, three times at vertex 98).
  double cloth_surface_m = 0.015;
  // A grasp point whose pixel lies on the table, or nearer the garment's edge than inset_m, is
  // moved to the nearest pixel of the observed mask that deep, up to this far: a point carried by
  // its contour point's displacement (inside_outline) can fall past a laid garment that came out
  // smaller than predicted (the infant pants at e2e seed 17), and the inset can cross a narrow
  // strip or a fold's gap. Farther than this is refused (the cloth is not where it was expected).
  double max_onto_cloth_px = 30;
  // Where the table's top ends (unset: its plane is taken as unbounded). A grasp point is kept
  // table_edge_inset_m inside the top's edges, moved like a point off the cloth when it is not:
  // cloth seen past an edge hangs over it, and its pixel meets the table's plane beyond the table
  // (the 2026-12-24 demo: a t-shirt's shoulder found 1.2 cm in front of the near edge), where
  // the jaws close on the edge's air. The cloth on the top beside it is cloth a few cm along.
  std::optional<robot::OrientedBox> table_top;
  double table_edge_inset_m = 0.02;
  // Whether an arm can take a grasp pose (unset: every pose). A point the plan found in reach can
  // be seen a little out of it (the 2026-12-24 demo: the right arm's IK ended 2.2 cm short of
  // (0.86, 0.12)); the grasp then moves to the nearest cloth deep enough that is in reach, as it
  // moves off a gap. Called on pixels 2 px apart only, so that an arm out of reach of the whole
  // neighbourhood costs hundreds of IK solves, not thousands.
  std::function<bool(robot::Side side, const Eigen::Isometry3d& grasp_pose)> reachable;
  // A garment seen covering less than this fraction of the predicted outline's area is not
  // where it was laid (at e2e seed 18 the infant pants slid off the table's near edge during the
  // lay-down and a blob of 1/20 the area, in front of the table, was "aligned" to the prediction):
  // refused before any point is located on it.
  double min_area_ratio = 0.5;
};

struct LocatedGrasp {
  int vertex = -1;
  Eigen::Vector2d vertex_px = Eigen::Vector2d::Zero();  // the laid-down vertex projected
  int predicted_index = -1;                             // into LocatedGrasps::predicted
  int observed_index = -1;                              // into LocatedGrasps::observed
  double vertex_to_contour_px = 0;
  bool inside_outline = false;     // found by its nearest contour point's displacement
  double moved_onto_cloth_px = 0;  // how far the grasp pixel was moved onto the cloth, or onto
                                   // the table top or into reach (0: not)
  Eigen::Vector3d edge_point_m = Eigen::Vector3d::Zero();  // the observed contour point's
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();  // the grasp: inset_m inside, on the table
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

struct LocatedGrasps {
  LocatedGrasp left, right;
  vision::Contour predicted, observed;
  align::DtwAlignment alignment;  // (predicted index, observed index)
};

// `laid`: the predicted on-table configuration of the state being laid down, `triangles` its
// mesh's. `observed_mask`: the segmented table frame of `camera` (the same exclusions applied as
// `exclude`). `next`: the vertices the left and right grippers grasp next. Errors: no garment in
// a mask, a garment seen smaller than min_area_ratio of the prediction, a grasp vertex behind the
// camera or farther than max_vertex_to_contour_px from the predicted contour, a pixel whose ray
// misses the table, a grasp point with no cloth inset_m deep within max_onto_cloth_px of it (on
// the table top and in reach, when the options say where those are).
// 1 for each vertex of `laid` that locate_grasp_targets can find: its projection within
// options.max_vertex_to_contour_px of the predicted contour; all 0 when there is no contour.
std::vector<uint8_t> locatable_vertices(const vision::PinholeCamera& camera, const LaidDown& laid,
                                        std::span<const std::array<int, 3>> triangles,
                                        const GraspTargetOptions& options = {},
                                        std::span<const vision::MaskRegion> exclude = {});

Result<LocatedGrasps> locate_grasp_targets(const vision::PinholeCamera& camera,
                                           const vision::Plane& table, const LaidDown& laid,
                                           std::span<const std::array<int, 3>> triangles,
                                           const cv::Mat1b& observed_mask, GraspState next,
                                           const GraspParameters& grasp,
                                           const GraspTargetOptions& options = {},
                                           std::span<const vision::MaskRegion> exclude = {});

}  // namespace unfurl::plan
