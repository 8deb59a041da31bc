// Fig. 8 on synthetic frames: the small towel laid down from one long side (top_left,
// bottom_left), observed by the head camera of firmware-config/camera.yaml as a rendered
// silhouette of a perturbed copy of the predicted configuration (turned, shifted, shortened);
// the other two corners are found by following the DTW alignment and must land near where they
// really are.
#include "unfurl/plan/grasp_targets.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <opencv2/imgproc.hpp>

#include "test_articles.hpp"
#include "test_meshes.hpp"
#include "unfurl/vision/silhouette.hpp"

namespace unfurl::plan {
namespace {

using testing::require;
using testing::small_towel;

struct Scene {
  vision::CameraCalibration calibration = require(
      vision::load_camera_calibration(testing::source_dir() + "/firmware-config/camera.yaml"));
  robot::RobotModel robot =
      require(robot::load_robot_model(testing::source_dir() + "/firmware-config/pr2.yaml"));
  const testing::SimulatedArticle& towel = small_towel();
  GraspState held{towel.landmark("top_left"), towel.landmark("bottom_left")};
  GraspState next{towel.landmark("top_right"), towel.landmark("bottom_right")};
  LaidDown laid;

  Scene() {
    const auto& record = towel.record(held.left, held.right);
    laid = require(lay_down(record.positions_m, held.left, held.right, robot.table, {}));
  }
};

// The laid-down cloth turned by `yaw_rad` about the vertical through the grippers' midpoint,
// stretched by `scale_x` away from the near edge and shifted by `shift_m`.
Eigen::Matrix3Xd perturbed(const LaidDown& laid, double yaw_rad, double scale_x,
                           const Eigen::Vector3d& shift_m) {
  const Eigen::Vector3d pivot = (laid.left_gripper_m + laid.right_gripper_m) / 2;
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
  Eigen::Matrix3Xd out = laid.positions_m;
  for (int v = 0; v < out.cols(); ++v) {
    Eigen::Vector3d p = laid.positions_m.col(v) - pivot;
    p.x() *= scale_x;
    out.col(v) = pivot + turn * p + shift_m;
  }
  return out;
}

// What the head sees of cloth laid at `positions_m`: its visible surface a little above the table
// (GraspTargetOptions::cloth_surface_m), as the world's cloth lies.
const double kSurfaceM = GraspTargetOptions{}.cloth_surface_m;
cv::Mat1b seen(const vision::PinholeCamera& camera, const Eigen::Matrix3Xd& positions_m,
               std::span<const std::array<int, 3>> triangles) {
  Eigen::Matrix3Xd surface = positions_m;
  surface.row(2).array() += kSurfaceM;
  return vision::render_silhouette(camera, surface, triangles);
}
// A table point's pixel where the cloth's surface above it is seen.
std::optional<Eigen::Vector2d> seen_at(const vision::PinholeCamera& camera,
                                       const Eigen::Vector3d& table_point_m) {
  return camera.project(table_point_m + Eigen::Vector3d(0, 0, kSurfaceM));
}

void expect_found(const Scene& scene, const Eigen::Matrix3Xd& truth, double tolerance_m,
                  double* worst_naive_m = nullptr) {
  const auto& triangles = scene.towel.garment.mesh.triangles;
  const auto& camera = scene.calibration.stereo.left;
  const cv::Mat1b observed = seen(camera, truth, triangles);
  const auto found = locate_grasp_targets(camera, scene.calibration.table, scene.laid, triangles,
                                          observed, scene.next, GraspParameters{});
  ASSERT_TRUE(found.ok()) << found.error().message;
  double naive = 0;
  for (const LocatedGrasp* grasp : {&found->left, &found->right}) {
    const Eigen::Vector3d true_point = truth.col(grasp->vertex);
    SCOPED_TRACE(::testing::Message() << "vertex " << grasp->vertex);
    EXPECT_LT((grasp->edge_point_m - true_point).norm(), tolerance_m)
        << "found " << grasp->edge_point_m.transpose() << " true " << true_point.transpose();
    EXPECT_NEAR(grasp->edge_point_m.z(), scene.robot.table_top_z_m(), 1e-6);
    // The grasp itself lies inset_m inside the outline, on the table, on the garment.
    EXPECT_NEAR((grasp->point_m - grasp->edge_point_m).norm(), GraspTargetOptions{}.inset_m, 1e-6);
    EXPECT_NEAR(grasp->point_m.z(), scene.robot.table_top_z_m(), 1e-6);
    const auto inside_px = seen_at(camera, grasp->point_m);
    ASSERT_TRUE(inside_px.has_value());
    EXPECT_NE(observed(int(std::lround(inside_px->y())), int(std::lround(inside_px->x()))), 0)
        << "the grasp point is off the garment at " << inside_px->transpose();
    EXPECT_LT(grasp->vertex_to_contour_px, 3);  // corners are on the outline
    EXPECT_NEAR(grasp->pose.translation().z(), scene.robot.table_top_z_m() + 0.005, 1e-9);
    EXPECT_LT((grasp->pose.translation().head<2>() - grasp->point_m.head<2>()).norm(), 1e-9);
    EXPECT_TRUE(grasp->pose.linear().col(2).isApprox(-Eigen::Vector3d::UnitZ()));
    naive = std::max(naive, (scene.laid.positions_m.col(grasp->vertex) - true_point).norm());
  }
  EXPECT_EQ(found.value().left.vertex, scene.next.left);
  EXPECT_EQ(found.value().right.vertex, scene.next.right);
  if (worst_naive_m) *worst_naive_m = naive;
}

TEST(GraspTargets, AnObservationThatMatchesThePredictionGivesTheLaidDownPoints) {
  const Scene scene;
  expect_found(scene, scene.laid.positions_m, 0.01);
}

TEST(GraspTargets, FollowingTheAlignmentFindsTheCornersOfATurnedAndShiftedTowel) {
  const Scene scene;
  const double yaw = 5 * std::numbers::pi / 180;
  double naive = 0;
  expect_found(scene, perturbed(scene.laid, yaw, 1.0, {0.02, -0.02, 0}), 0.01, &naive);
  EXPECT_GT(naive, 0.035);  // taking the predicted points as they are would miss by more
}

TEST(GraspTargets, FollowingTheAlignmentFindsTheCornersOfAShorterLaidTowel) {
  const Scene scene;
  double naive = 0;
  expect_found(scene, perturbed(scene.laid, -0.05, 0.85, {0.0, 0.015, 0}), 0.01, &naive);
  EXPECT_GT(naive, 0.035);
}

// Not one of the cases the default feature weights were chosen on.
TEST(GraspTargets, FollowingTheAlignmentFindsTheCornersOfALongerTurnedTowel) {
  const Scene scene;
  double naive = 0;
  expect_found(scene, perturbed(scene.laid, -0.06, 1.08, {-0.01, -0.025, 0}), 0.015, &naive);
  EXPECT_GT(naive, 0.03);
}

TEST(GraspTargets, AVertexJustInsideTheOutlineMovesWithItsNearestContourPoint) {
  const Scene scene;
  const auto& garment = scene.towel.garment;
  const auto& camera = scene.calibration.stereo.left;
  // An interior vertex 2–4 cm inside the outline, on the far half (its projection a few tens
  // of pixels inside the silhouette).
  int inside = -1;
  for (int v = garment.outline_vertex_count; v < garment.mesh.vertex_count() && inside < 0; ++v) {
    const Eigen::Vector2d uv = garment.rest_uv_m.col(v);
    const double depth = std::min({0.125 - std::abs(uv.x()), uv.y(), 0.40 - uv.y()});
    if (depth > 0.02 && depth < 0.04 && uv.y() < 0.2) inside = v;
  }
  ASSERT_GE(inside, 0);
  const Eigen::Matrix3Xd truth = perturbed(scene.laid, 0.04, 1.0, {0.02, -0.015, 0});
  const auto& triangles = garment.mesh.triangles;
  const cv::Mat1b observed = seen(camera, truth, triangles);
  const auto found =
      require(locate_grasp_targets(camera, scene.calibration.table, scene.laid, triangles, observed,
                                   {scene.next.left, inside}, GraspParameters{}));
  EXPECT_FALSE(found.left.inside_outline);
  EXPECT_TRUE(found.right.inside_outline) << found.right.vertex_to_contour_px << " px";
  const double naive = (scene.laid.positions_m.col(inside) - truth.col(inside)).norm();
  const double error = (found.right.point_m - truth.col(inside)).norm();
  EXPECT_LT(error, 0.015) << "naive " << naive;
  EXPECT_LT(error, naive / 2);
}

TEST(GraspTargets, AGraspPointOffTheClothMovesOntoTheNearestClothDeepEnough) {
  const Scene scene;
  const auto& triangles = scene.towel.garment.mesh.triangles;
  const auto& camera = scene.calibration.stereo.left;
  const Eigen::Matrix3Xd truth = perturbed(scene.laid, 0.05, 0.97, {0.015, 0.02, 0});
  cv::Mat1b observed = seen(camera, truth, triangles);
  const auto undisturbed = require(locate_grasp_targets(camera, scene.calibration.table, scene.laid,
                                                        triangles, observed, scene.next, {}));
  EXPECT_EQ(undisturbed.left.moved_onto_cloth_px, 0);
  EXPECT_EQ(undisturbed.right.moved_onto_cloth_px, 0);
  // A gap in the cloth where the left grasp would go (a hole, a fold's shadow) behind a rim of
  // the cloth's edge two pixels wide, so the outer contour and the alignment stay the same.
  const auto projected = seen_at(camera, undisturbed.left.point_m);
  ASSERT_TRUE(projected.has_value());
  const Eigen::Vector2d at = *projected;
  constexpr int gap_px = 8;
  cv::Mat1b inner;
  cv::erode(observed, inner, cv::Mat(), cv::Point(-1, -1), 2);
  const cv::Mat1b rim = observed - inner;
  cv::circle(observed, cv::Point(int(std::lround(at.x())), int(std::lround(at.y()))), gap_px,
             cv::Scalar(0), cv::FILLED);
  observed |= rim;
  const auto found = require(locate_grasp_targets(camera, scene.calibration.table, scene.laid,
                                                  triangles, observed, scene.next, {}));
  EXPECT_EQ(found.right.moved_onto_cloth_px, 0);
  EXPECT_GT(found.left.moved_onto_cloth_px, gap_px);
  EXPECT_LT(found.left.moved_onto_cloth_px, 4 * gap_px);
  const auto moved_px = seen_at(camera, found.left.point_m);
  ASSERT_TRUE(moved_px.has_value());
  const Eigen::Vector2d moved = *moved_px;
  EXPECT_NE(observed(int(std::lround(moved.y())), int(std::lround(moved.x()))), 0)
      << "still off the cloth at " << moved.transpose();
  EXPECT_NEAR(found.left.point_m.z(), scene.robot.table_top_z_m(), 1e-6);
  EXPECT_LT((found.left.point_m - undisturbed.left.point_m).norm(), 0.04);
  // No cloth near enough: refused, saying where.
  GraspTargetOptions strict;
  strict.max_onto_cloth_px = gap_px / 2;
  const auto refused = locate_grasp_targets(camera, scene.calibration.table, scene.laid, triangles,
                                            observed, scene.next, {}, strict);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("no cloth"), std::string::npos) << refused.error().message;
}

bool on_cloth(const vision::PinholeCamera& camera, const cv::Mat1b& observed,
              const Eigen::Vector3d& table_point_m) {
  const auto px = seen_at(camera, table_point_m);
  return px && observed(int(std::lround(px->y())), int(std::lround(px->x()))) != 0;
}

// The towel seen exactly as laid, and its next pair located with no table edge or reach limit.
struct SeenAsLaid {
  Scene scene;
  const std::vector<std::array<int, 3>>& triangles = scene.towel.garment.mesh.triangles;
  const vision::PinholeCamera& camera = scene.calibration.stereo.left;
  cv::Mat1b observed = seen(camera, scene.laid.positions_m, triangles);
  LocatedGrasps free = require(locate_grasp_targets(camera, scene.calibration.table, scene.laid,
                                                    triangles, observed, scene.next, {}));
};

TEST(GraspTargets, AGraspPointPastTheTablesEdgeMovesOntoTheClothOnTheTableTop) {
  const SeenAsLaid seen_as_laid;
  const auto& [scene, triangles, camera, observed, free] = seen_as_laid;
  // A table whose far edge runs 5 mm short of both far corners (found on the cloth that hangs
  // over it, as it is seen).
  GraspTargetOptions options;
  options.table_top = scene.robot.table;
  const double far_edge_x =
      options.table_top->pose.translation().x() + options.table_top->half_extents_m.x();
  const double shift_m =
      std::min(free.left.point_m.x(), free.right.point_m.x()) - 0.005 - far_edge_x;
  options.table_top->pose.translation().x() += shift_m;
  ASSERT_FALSE(over_table_top(*options.table_top, free.left.point_m));
  ASSERT_FALSE(over_table_top(*options.table_top, free.right.point_m));
  const auto found = require(locate_grasp_targets(camera, scene.calibration.table, scene.laid,
                                                  triangles, observed, scene.next, {}, options));
  for (const auto& [g, before] :
       {std::pair{&found.left, &free.left}, {&found.right, &free.right}}) {
    EXPECT_TRUE(over_table_top(*options.table_top, g->point_m, options.table_edge_inset_m - 1e-3))
        << "vertex " << g->vertex << " at " << g->point_m.transpose();
    EXPECT_TRUE(on_cloth(camera, observed, g->point_m)) << g->point_m.transpose();
    EXPECT_GT(g->moved_onto_cloth_px, 0);
    // As near as the edge allows: 2.5 cm in x, and not much farther.
    EXPECT_LT((g->point_m - before->point_m).norm(), 0.04);
  }
}

TEST(GraspTargets, AGraspPointOutOfReachMovesToTheNearestClothInReachOrIsRefusedSayingSo) {
  const SeenAsLaid seen_as_laid;
  const auto& [scene, triangles, camera, observed, free] = seen_as_laid;
  // The left arm reaches only grasps 2 cm nearer the towel's middle than the free one.
  const Eigen::Vector2d middle = scene.laid.positions_m.rowwise().mean().head<2>();
  const double free_from_middle_m = (free.left.point_m.head<2>() - middle).norm();
  const auto in_left_reach = [&](const Eigen::Isometry3d& pose) {
    return (pose.translation().head<2>() - middle).norm() <= free_from_middle_m - 0.02;
  };
  int right_checks = 0;
  GraspTargetOptions options;
  options.reachable = [&](robot::Side side, const Eigen::Isometry3d& pose) {
    if (side == robot::Side::right) return ++right_checks, true;
    return in_left_reach(pose);
  };
  const auto found = require(locate_grasp_targets(camera, scene.calibration.table, scene.laid,
                                                  triangles, observed, scene.next, {}, options));
  EXPECT_TRUE(in_left_reach(found.left.pose)) << found.left.point_m.transpose();
  EXPECT_TRUE(on_cloth(camera, observed, found.left.point_m));
  EXPECT_GT(found.left.moved_onto_cloth_px, 0);
  EXPECT_LT((found.left.point_m - free.left.point_m).norm(), 0.035);
  EXPECT_EQ(right_checks, 1);  // in reach where it was: not moved
  EXPECT_EQ(found.right.moved_onto_cloth_px, 0);
  EXPECT_LT((found.right.point_m - free.right.point_m).norm(), 1e-9);
  // Nowhere in reach: refused, saying why.
  options.reachable = [](robot::Side, const Eigen::Isometry3d&) { return false; };
  const auto refused = locate_grasp_targets(camera, scene.calibration.table, scene.laid, triangles,
                                            observed, scene.next, {}, options);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("out of reach"), std::string::npos)
      << refused.error().message;
}

TEST(GraspTargets, AnInteriorVertexASmallBlobOrAnEmptyFrameIsRefused) {
  const Scene scene;
  const auto& triangles = scene.towel.garment.mesh.triangles;
  const auto& camera = scene.calibration.stereo.left;
  const cv::Mat1b observed = seen(camera, scene.laid.positions_m, triangles);
  const auto& garment = scene.towel.garment;
  int interior = -1;
  double deepest = 0;
  for (int v = garment.outline_vertex_count; v < garment.mesh.vertex_count(); ++v) {
    const Eigen::Vector2d uv = garment.rest_uv_m.col(v);
    const double inside = std::min({0.125 - std::abs(uv.x()), uv.y(), 0.40 - uv.y()});
    if (inside > deepest) deepest = inside, interior = v;
  }
  const auto refused =
      locate_grasp_targets(camera, scene.calibration.table, scene.laid, triangles, observed,
                           {scene.next.left, interior}, GraspParameters{});
  ASSERT_FALSE(refused.ok());
  // locatable_vertices says so beforehand, and passes the pair it finds.
  const std::vector<uint8_t> locatable = locatable_vertices(camera, scene.laid, triangles);
  ASSERT_EQ(locatable.size(), size_t(garment.mesh.vertex_count()));
  EXPECT_EQ(locatable[size_t(interior)], 0);
  EXPECT_EQ(locatable[size_t(scene.next.left)], 1);
  EXPECT_EQ(locatable[size_t(scene.next.right)], 1);
  EXPECT_NE(refused.error().message.find("from the predicted contour"), std::string::npos)
      << refused.error().message;
  // A blob of cloth far smaller than the laid garment (it slid off the table): refused.
  cv::Mat1b blob(observed.size(), uchar(0));
  const auto centre = camera.project((scene.laid.left_gripper_m + scene.laid.right_gripper_m) / 2);
  ASSERT_TRUE(centre.has_value());
  cv::circle(blob, cv::Point(int(centre->x()), int(centre->y())), 12, cv::Scalar(255), cv::FILLED);
  const auto slid = locate_grasp_targets(camera, scene.calibration.table, scene.laid, triangles,
                                         blob, scene.next, {});
  ASSERT_FALSE(slid.ok());
  EXPECT_NE(slid.error().message.find("not where it was laid"), std::string::npos)
      << slid.error().message;
  const cv::Mat1b empty(observed.size(), uchar(0));
  EXPECT_FALSE(locate_grasp_targets(camera, scene.calibration.table, scene.laid, triangles, empty,
                                    scene.next, GraspParameters{})
                   .ok());
}

}  // namespace
}  // namespace unfurl::plan
