// The world's cloth behaves like cloth (issue #3 §4): these are physical checks of the MuJoCo
// model, not of the estimator's simulator.
#include "unfurl/world/cloth_world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <string>

#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/geodesic.hpp"
#include "unfurl/world/ground_truth.hpp"
#include "unfurl/world/motion.hpp"
#include "unfurl/world/scene_script.hpp"
#include "unfurl/world/world_garment.hpp"

namespace unfurl::world {
namespace {

std::string garment_path(const std::string& name) {
  const char* dir = std::getenv("UNFURL_SOURCE_DIR");
  return std::string(dir ? dir : ".") + "/garments/test/" + name + ".yaml";
}

struct Scene {
  WorldGarment garment;
  std::unique_ptr<ClothWorld> cloth;
};

Scene make_scene(const std::string& name, std::uint64_t seed, double yaw_rad = 1.8,
                 const ClothParameters& parameters = {}) {
  auto spec = garment::load_garment(garment_path(name));
  EXPECT_TRUE(spec.ok()) << spec.error().message;
  auto garment = make_world_garment(*spec, seed);
  EXPECT_TRUE(garment.ok()) << garment.error().message;
  TableBox table;
  const double radius_m =
      parameters.sphere_radius_per_edge * mean_edge_length_m(garment->mesh.mesh);
  auto layout = layout_flat(garment->mesh, table, radius_m, table.centre_m.head<2>(), yaw_rad);
  auto cloth = ClothWorld::create(garment->mesh.mesh, layout, parameters, table);
  EXPECT_TRUE(cloth.ok()) << cloth.error().message;
  EXPECT_TRUE((*cloth)->settle(3.0).ok());
  return Scene{std::move(*garment), std::move(*cloth)};
}

// Picks the cloth up by `vertex` (from above) and lifts it to `height_m`, then moves it off the
// table's front edge so that it hangs freely.
void pick_up_and_hang(ClothWorld& cloth, int vertex, double height_m = 1.6) {
  const Eigen::Vector3d p = cloth.positions_m().col(vertex);
  ASSERT_TRUE(
      move_gripper(cloth, kLeftGripper, pose_from_above(p + Eigen::Vector3d(0, 0, 0.1)), 2.0));
  ASSERT_TRUE(move_gripper(cloth, kLeftGripper, pose_from_above(p)));
  ASSERT_FALSE(cloth.close_gripper(kLeftGripper).vertices.empty());
  ASSERT_TRUE(
      move_gripper(cloth, kLeftGripper, pose_from_above(Eigen::Vector3d(p.x(), p.y(), height_m))));
  const double front_x_m = cloth.table().centre_m.x() - cloth.table().half_size_m.x();
  ASSERT_TRUE(move_gripper(cloth, kLeftGripper,
                           pose_from_above(Eigen::Vector3d(front_x_m - 0.25, 0.0, height_m))));
}

// Both grippers close on the garment's desired pair where it lies (from above); `pa` and `pb`
// are where the two vertices were.
void grasp_desired_pair(Scene& scene, Eigen::Vector3d& pa, Eigen::Vector3d& pb) {
  auto& cloth = *scene.cloth;
  const int a = scene.garment.mesh.desired[0], b = scene.garment.mesh.desired[1];
  pa = cloth.positions_m().col(a);
  pb = cloth.positions_m().col(b);
  ASSERT_TRUE(move_gripper(cloth, kLeftGripper, pose_from_above(pa), 2.0));
  ASSERT_TRUE(move_gripper(cloth, kRightGripper, pose_from_above(pb), 2.0));
  ASSERT_FALSE(cloth.close_gripper(kLeftGripper).vertices.empty());
  ASSERT_FALSE(cloth.close_gripper(kRightGripper).vertices.empty());
}

TEST(ClothWorld, LaidOnTheTableItSettlesAboveItUnstretched) {
  auto scene = make_scene("hand_towel", 1);
  auto settled = scene.cloth->settle(3.0);  // again: it stays settled
  ASSERT_TRUE(settled.ok()) << settled.error().message;
  EXPECT_LT(*settled, 3.0) << "never settled";
  // Resting spheres sink into the table by MuJoCo's soft-contact depth, not more (1 mm).
  EXPECT_GT(scene.cloth->min_clearance_above_table_m(), -0.001);
  EXPECT_LT(scene.cloth->max_stretch(), 1.03);
}

TEST(ClothWorld, HangingFromOnePointTheLowestVertexIsAmongTheFarthest) {
  auto scene = make_scene("hand_towel", 2);
  const auto& garment = scene.garment;
  const int held = garment.mesh.landmarks.at(garment::landmark_names(garment.actual.type)[0]);
  pick_up_and_hang(*scene.cloth, held);
  ASSERT_TRUE(scene.cloth->settle(4.0).ok());
  const Eigen::Matrix3Xd x = scene.cloth->positions_m();
  Eigen::Index lowest = 0;
  x.row(2).minCoeff(&lowest);
  // Cloth hanging from a corner: the lowest point is the far corner region, i.e. among the 10%
  // of vertices geodesically farthest from the held one.
  auto distance = garment::geodesic_distances_from(garment.mesh.mesh, held);
  ASSERT_TRUE(distance.ok()) << distance.error().message;
  std::vector<double> sorted(distance->data(), distance->data() + distance->size());
  std::sort(sorted.begin(), sorted.end());
  const double threshold_m = sorted[static_cast<std::size_t>(0.9 * sorted.size())];
  EXPECT_GE((*distance)[lowest], threshold_m)
      << "lowest vertex " << lowest << " is only " << (*distance)[lowest] << " m from the grasp";
  // It hangs: the lowest point is about the garment's diagonal below the gripper.
  const double drop_m = scene.cloth->gripper_pose(kLeftGripper).translation().z() - x(2, lowest);
  EXPECT_GT(drop_m, 0.8 * sorted.back());
  EXPECT_LT(drop_m, 1.05 * sorted.back());
  EXPECT_LT(scene.cloth->max_stretch(), 1.05);
}

TEST(ClothWorld, TwoPointHangSettles) {
  auto scene = make_scene("hand_towel", 3);
  auto& cloth = *scene.cloth;
  const auto& garment = scene.garment;
  const int a = garment.mesh.desired[0], b = garment.mesh.desired[1];
  const Eigen::Vector3d pa = cloth.positions_m().col(a), pb = cloth.positions_m().col(b);
  ASSERT_TRUE(move_gripper(cloth, kLeftGripper, pose_from_above(pa), 2.0));
  ASSERT_TRUE(move_gripper(cloth, kRightGripper, pose_from_above(pb), 2.0));
  ASSERT_FALSE(cloth.close_gripper(kLeftGripper).vertices.empty());
  ASSERT_FALSE(cloth.close_gripper(kRightGripper).vertices.empty());
  const double sep_m = 0.9 * (pa - pb).norm();
  const double front_x_m = cloth.table().centre_m.x() - cloth.table().half_size_m.x() - 0.25;
  ASSERT_TRUE(move_grippers(cloth, pose_from_above({pa.x(), pa.y(), 1.5}),
                            pose_from_above({pb.x(), pb.y(), 1.5})));
  ASSERT_TRUE(move_grippers(cloth, pose_from_above({front_x_m, sep_m / 2, 1.5}),
                            pose_from_above({front_x_m, -sep_m / 2, 1.5})));
  auto settled = cloth.settle(5.0);
  ASSERT_TRUE(settled.ok()) << settled.error().message;
  EXPECT_LT(*settled, 5.0) << "two-point hang never settled; slipped "
                           << cloth.slipped_count(kLeftGripper) << " + "
                           << cloth.slipped_count(kRightGripper) << " vertices";
  EXPECT_LT(cloth.max_stretch(), 1.05);
  // Held by two corners of one short side, the towel's lowest point is about its length down.
  const Eigen::Matrix3Xd x = cloth.positions_m();
  EXPECT_LT(x.row(2).minCoeff(), 1.5 - 0.5 * garment.actual.measurements_m.begin()->second);
  const auto truth = ground_truth(cloth, garment);
  EXPECT_EQ(truth.held[kLeftGripper].front().world_vertex, a);
  EXPECT_EQ(truth.held[kRightGripper].front().world_vertex, b);
  // Hanging from 1.5 m, clear of the table: none of it on the table, all of it below the grips.
  EXPECT_EQ(truth.on_table_fraction, 0.0);
  EXPECT_NEAR(truth.cloth_max_m.z(), 1.5, 0.03);
  EXPECT_NEAR(truth.cloth_min_m.z(), x.row(2).minCoeff(), 1e-12);
  // The lowest point is that lowest vertex, on the far short side from the grips.
  const int lowest = truth.lowest_point.world_vertex;
  ASSERT_GE(lowest, 0);
  EXPECT_EQ(x(2, lowest), x.row(2).minCoeff());
  EXPECT_EQ(truth.lowest_point.catalogue_uv_m, Eigen::Vector2d(garment.catalogue_uv_m.col(lowest)));
  EXPECT_GT((garment.catalogue_uv_m.col(lowest) - garment.catalogue_uv_m.col(a)).norm(),
            0.5 * garment.catalogue.measurements_m.begin()->second);
}

TEST(ClothWorld, IdenticalSeedsGiveIdenticalRuns) {
  // The garment seed draws the world's measurements (and so its mesh); the crumple seed the heap.
  auto run = [](std::uint64_t garment_seed, std::uint64_t crumple_seed) {
    auto scene = make_scene("hand_towel", garment_seed);
    EXPECT_TRUE(crumple(*scene.cloth, crumple_seed));
    return scene.cloth->positions_m();
  };
  const Eigen::Matrix3Xd first = run(11, 11), again = run(11, 11), other = run(11, 12);
  ASSERT_EQ(first.cols(), again.cols());
  ASSERT_EQ(first.cols(), other.cols());
  EXPECT_EQ((first - again).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT((first - other).cwiseAbs().maxCoeff(), 0.01);
}

TEST(ClothWorld, CrumpledClothLiesOnTheTableInAHeap) {
  auto scene = make_scene("tshirt_m", 5);
  ASSERT_TRUE(crumple(*scene.cloth, 5));
  EXPECT_GT(scene.cloth->min_clearance_above_table_m(), -0.002);
  EXPECT_LT(scene.cloth->max_stretch(), 1.05);
  EXPECT_GE(fraction_on_table(*scene.cloth), 0.98);
  // A heap, not a spread garment: its footprint is well below the flat garment's.
  const Eigen::Matrix3Xd x = scene.cloth->positions_m();
  const Eigen::Vector2d extent =
      x.topRows<2>().rowwise().maxCoeff() - x.topRows<2>().rowwise().minCoeff();
  const Eigen::Matrix3Xd& rest = scene.garment.mesh.mesh.rest_m;
  const Eigen::Vector2d flat =
      rest.topRows<2>().rowwise().maxCoeff() - rest.topRows<2>().rowwise().minCoeff();
  EXPECT_LT(extent.prod(), 0.8 * flat.prod());
  EXPECT_GT(x.row(2).maxCoeff() - scene.cloth->table().top_z_m(),
            4 * scene.cloth->sphere_radius_m())
      << "no folds: the cloth lies flat";
}

TEST(ClothWorld, ClothDroppedOffTheTableLiesOnTheFloorAndACrumplePutsItBack) {
  auto scene = make_scene("hand_towel", 6);
  ClothWorld& cloth = *scene.cloth;
  pick_up_and_hang(cloth, 0, 1.2);
  cloth.open_gripper(kLeftGripper);
  ASSERT_TRUE(move_gripper(cloth, kLeftGripper, park_pose(kLeftGripper), 2.0));
  ASSERT_TRUE(cloth.settle(3.0));
  const Eigen::Matrix3Xd dropped = cloth.positions_m();
  EXPECT_EQ(fraction_on_table(cloth), 0.0);
  // On the floor (z = 0), not falling through it or for ever.
  EXPECT_GT(dropped.row(2).minCoeff(), 0.0);
  EXPECT_LT(dropped.row(2).maxCoeff(), 0.2);
  ASSERT_TRUE(crumple(cloth, 6));
  EXPECT_GE(fraction_on_table(cloth), 0.98);
  EXPECT_GT(cloth.min_clearance_above_table_m(), -0.002);
}
TEST(ClothWorld, CrumplesOfATowelLongerThanTheTableIsDeepEndOnTheTable) {
  // The evaluation's world at hand_towel seed 100001 (its layout's yaw): the first swirl hung the
  // towel over the far edge and, before the heap was drawn back before the release, every
  // crumple after it lost the towel over one edge or the other.
  // Built as eval::run_world_sequence builds it: laid out and crumpled at once.
  constexpr std::uint64_t kSeed = 100001;
  auto spec = garment::load_garment(garment_path("hand_towel"));
  ASSERT_TRUE(spec.ok()) << spec.error().message;
  auto garment = make_world_garment(*spec, kSeed);
  ASSERT_TRUE(garment.ok()) << garment.error().message;
  const TableBox table;
  const ClothParameters parameters;
  const double radius_m =
      parameters.sphere_radius_per_edge * mean_edge_length_m(garment->mesh.mesh);
  auto cloth = ClothWorld::create(garment->mesh.mesh,
                                  layout_flat(garment->mesh, table, radius_m,
                                              table.centre_m.head<2>(), 1.6 + double(kSeed % 7)),
                                  parameters, table);
  ASSERT_TRUE(cloth.ok()) << cloth.error().message;
  for (int g : {kLeftGripper, kRightGripper}) (*cloth)->set_gripper_pose(g, park_pose(g));
  const Status crumpled = crumple(**cloth, kSeed);
  ASSERT_TRUE(crumpled) << crumpled.error().message;
  EXPECT_GE(fraction_on_table(**cloth), 0.98);
}

TEST(ClothWorld, ClosingTheGripperOnAFoldPinsDistantPoints) {
  auto scene = make_scene("hand_towel", 4);
  auto& cloth = *scene.cloth;
  // Fold the towel over onto itself (carry one short edge's corner over the other), then grasp
  // through both layers.
  const auto& garment = scene.garment;
  const int a = garment.mesh.desired[0];
  const Eigen::Matrix3Xd x0 = cloth.positions_m();
  Eigen::Index far = 0;
  (x0.colwise() - x0.col(a)).colwise().norm().maxCoeff(&far);
  ASSERT_TRUE(move_gripper(cloth, kLeftGripper, pose_from_above(x0.col(far)), 2.0));
  ASSERT_FALSE(cloth.close_gripper(kLeftGripper).vertices.empty());
  const Eigen::Vector3d over = x0.col(a) + Eigen::Vector3d(0, 0, 0.1);
  ASSERT_TRUE(
      move_gripper(cloth, kLeftGripper,
                   pose_from_above(0.5 * (x0.col(far) + x0.col(a)) + Eigen::Vector3d(0, 0, 0.3))));
  ASSERT_TRUE(move_gripper(cloth, kLeftGripper, pose_from_above(over)));
  ASSERT_TRUE(
      move_gripper(cloth, kLeftGripper, pose_from_above(x0.col(a) + Eigen::Vector3d(0, 0, 0.04))));
  cloth.open_gripper(kLeftGripper);
  ASSERT_TRUE(move_gripper(cloth, kLeftGripper, park_pose(kLeftGripper), 2.0));
  ASSERT_TRUE(cloth.settle(2.0).ok());
  // From above down to the table, as a table grasp is made: the fingers reach every layer. Aimed
  // 2.5 cm in from the bottom layer's corner towards the towel's middle, where the folded-over
  // corner lies on it (it lands a centimetre or two off the corner it was carried to).
  const Eigen::Matrix3Xd x1 = cloth.positions_m();
  const Eigen::Vector3d middle = x0.rowwise().mean();
  Eigen::Vector3d top = x1.col(a) + 0.025 * (middle - x1.col(a)).normalized();
  top.z() = cloth.table().top_z_m() + 0.005;
  ASSERT_TRUE(move_gripper(cloth, kRightGripper, pose_from_above(top), 2.0));
  const auto grasp = cloth.close_gripper(kRightGripper);
  auto distance = garment::geodesic_distances_from(garment.mesh.mesh, static_cast<int>(far));
  ASSERT_TRUE(distance.ok());
  double farthest_m = 0;
  for (int v : grasp.vertices) farthest_m = std::max(farthest_m, (*distance)[v]);
  EXPECT_GT(farthest_m, 0.2) << "the jaws closed on one layer only";
}

}  // namespace
}  // namespace unfurl::world

namespace unfurl::world {
namespace {

TEST(ClothWorld, JawsOffTheAimedPointCloseWhereTheyLandAndHoldWhatTheyCaught) {
  auto scene = make_scene("hand_towel", 6);
  auto& cloth = *scene.cloth;
  const Eigen::Matrix3Xd x = cloth.positions_m();
  const int aimed = scene.garment.mesh.desired[0];
  // Jaws that land on the vertex nearest 6 cm from the aimed one along the table's x.
  Eigen::Index landed = 0;
  (x.colwise() - (x.col(aimed) + Eigen::Vector3d(0.06, 0, 0))).colwise().norm().minCoeff(&landed);
  ASSERT_NE(landed, aimed);
  const Eigen::Vector3d offset_in_tool =
      pose_from_above(x.col(aimed)).linear().transpose() * (x.col(landed) - x.col(aimed));

  ASSERT_TRUE(move_gripper(cloth, kLeftGripper, pose_from_above(x.col(aimed)), 2.0));
  const auto grasp = cloth.close_gripper(kLeftGripper, {}, offset_in_tool);
  ASSERT_FALSE(grasp.vertices.empty());
  EXPECT_EQ(grasp.vertices.front(), landed);
  EXPECT_EQ(std::count(grasp.vertices.begin(), grasp.vertices.end(), aimed), 0);

  const Eigen::Vector3d before = cloth.positions_m().col(landed);
  ASSERT_TRUE(move_gripper(cloth, kLeftGripper,
                           pose_from_above(x.col(aimed) + Eigen::Vector3d(0, 0, 0.2))));
  const Eigen::Vector3d after = cloth.positions_m().col(landed);
  EXPECT_NEAR(after.z() - before.z(), 0.2, 0.01) << "the caught vertex did not follow the gripper";
  EXPECT_NEAR((after - before).head<2>().norm(), 0.0, 0.01);

  // Jaws that land beside the towel catch nothing.
  cloth.open_gripper(kLeftGripper);
  EXPECT_TRUE(cloth.close_gripper(kLeftGripper, {}, Eigen::Vector3d(0, 0, -1.0)).vertices.empty());
}

TEST(ClothWorld, JawsClosingBetweenVerticesPinchTheTriangleUnderThem) {
  auto scene = make_scene("hand_towel", 6);
  auto& cloth = *scene.cloth;
  const Eigen::Matrix3Xd x = cloth.positions_m();
  const JawGeometry jaws;
  // A triangle whose centre has no vertex within the jaws' footprint seen from above (the jaws
  // are 3 × 2.4 cm, the towel's vertices a few cm apart).
  const auto& triangles = cloth.mesh().triangles;
  std::optional<std::size_t> chosen;
  Eigen::Vector3d centre;
  for (std::size_t t = 0; t < triangles.size() && !chosen; ++t) {
    centre = (x.col(triangles[t][0]) + x.col(triangles[t][1]) + x.col(triangles[t][2])) / 3;
    const Eigen::Isometry3d to_tool = pose_from_above(centre).inverse();
    bool vertex_inside = false;
    for (Eigen::Index v = 0; v < x.cols(); ++v) {
      const Eigen::Vector3d local = to_tool * Eigen::Vector3d(x.col(v));
      vertex_inside |= std::abs(local.x()) <= jaws.half_gap_m + 0.003 &&
                       std::abs(local.y()) <= jaws.half_width_m + 0.003;
    }
    if (!vertex_inside) chosen = t;
  }
  ASSERT_TRUE(chosen) << "every triangle of the towel has a vertex under its centre's jaws";

  ASSERT_TRUE(move_gripper(cloth, kLeftGripper, pose_from_above(centre), 2.0));
  const auto grasp = cloth.close_gripper(kLeftGripper, jaws);
  ASSERT_EQ(grasp.vertices.size(), 1u) << "the jaws caught nothing between the vertices";
  const int caught = grasp.vertices.front();
  // The caught vertex is where the pinched fabric is: within an edge of the jaws' centre (the two
  // sheets of the flat towel coincide, so it may be the other sheet's vertex of the triangle).
  EXPECT_LT((x.col(caught) - centre).head<2>().norm(), 0.06);

  const Eigen::Vector3d before = cloth.positions_m().col(caught);
  ASSERT_TRUE(
      move_gripper(cloth, kLeftGripper, pose_from_above(centre + Eigen::Vector3d(0, 0, 0.2))));
  EXPECT_NEAR(cloth.positions_m().col(caught).z() - before.z(), 0.2, 0.01)
      << "the pinched vertex did not follow the gripper";
}

}  // namespace
}  // namespace unfurl::world

namespace unfurl::world {
namespace {

TEST(ClothWorld, HangingFromOnePointTheClothPullsTheGripperDownByItsWeight) {
  auto scene = make_scene("hand_towel", 3);
  auto& cloth = *scene.cloth;
  EXPECT_TRUE(cloth.gripper_force_n(kLeftGripper).isZero(0.0));  // holding nothing
  pick_up_and_hang(cloth, scene.garment.mesh.desired[0]);
  ASSERT_TRUE(cloth.settle(5.0).ok());
  ASSERT_TRUE(cloth.advance(0.5).ok());
  const double weight_n =
      9.81 * ClothParameters{}.areal_density_kg_m2 * scene.garment.mesh.mesh.rest_area_m2();
  const Eigen::Vector3d force = cloth.gripper_force_n(kLeftGripper);
  EXPECT_NEAR(force.z(), -weight_n, 0.05 * weight_n) << force.transpose();
  EXPECT_LT(force.head<2>().norm(), 0.05 * weight_n) << force.transpose();
  EXPECT_TRUE(cloth.gripper_force_n(kRightGripper).isZero(0.0));
}

TEST(ClothWorld, SpreadTautTheClothPullsTheGrippersTogether) {
  auto scene = make_scene("hand_towel", 7);
  auto& cloth = *scene.cloth;
  Eigen::Vector3d pa, pb;
  ASSERT_NO_FATAL_FAILURE(grasp_desired_pair(scene, pa, pb));
  const double rest_m = (pb - pa).norm();
  const Eigen::Vector3d along = (pb - pa) / rest_m,
                        mid = (pa + pb) / 2 + Eigen::Vector3d(0, 0, 0.5);
  // The inward pull on each gripper, along the line between them, held at `separation_m`.
  const auto pull_at = [&](double separation_m) {
    EXPECT_TRUE(move_grippers(cloth, pose_from_above(mid - along * separation_m / 2),
                              pose_from_above(mid + along * separation_m / 2)));
    EXPECT_TRUE(cloth.settle(3.0).ok());
    EXPECT_TRUE(cloth.advance(0.3).ok());
    return std::min(cloth.gripper_force_n(kLeftGripper).dot(along),
                    -cloth.gripper_force_n(kRightGripper).dot(along));
  };
  // Slack it is the hang's weight leaning on the grippers, a tenth of a newton; at the cloth's
  // length between them hardly more; a few percent further it is newtons (2026-12-24, towel seed
  // 7: 0.03 N at 0.8, 0.15 N at 1.0, 1.7 N at 1.06, 2.9 N at 1.08), well before it slips.
  const double slack_n = pull_at(0.8 * rest_m);
  const double at_length_n = pull_at(1.0 * rest_m);
  const double taut_n = pull_at(1.08 * rest_m);
  EXPECT_LT(slack_n, 0.1);
  EXPECT_LT(at_length_n, 0.5);
  EXPECT_GT(taut_n, 2.0);
  EXPECT_EQ(cloth.slipped_count(kLeftGripper) + cloth.slipped_count(kRightGripper), 0);
}

TEST(ClothWorld, SpreadWiderThanTheClothItSlipsOutOfAGripper) {
  auto scene = make_scene("hand_towel", 7);
  auto& cloth = *scene.cloth;
  Eigen::Vector3d pa, pb;
  ASSERT_NO_FATAL_FAILURE(grasp_desired_pair(scene, pa, pb));
  const Eigen::Vector3d up(0, 0, 0.4);
  ASSERT_TRUE(move_grippers(cloth, pose_from_above(pa + up), pose_from_above(pb + up)));
  ASSERT_TRUE(cloth.settle(3.0).ok());
  // Held at rest distance the grasp holds...
  EXPECT_EQ(cloth.slipped_count(kLeftGripper) + cloth.slipped_count(kRightGripper), 0);
  // ...pulled to 1.5 times the cloth between them, something gives.
  const Eigen::Vector3d outward = (pb - pa).normalized() * 0.25 * (pb - pa).norm();
  ASSERT_TRUE(move_gripper(cloth, kRightGripper, pose_from_above(pb + up + outward), 0.2));
  ASSERT_TRUE(move_gripper(cloth, kLeftGripper, pose_from_above(pa + up - outward), 0.2));
  EXPECT_GT(cloth.slipped_count(kLeftGripper) + cloth.slipped_count(kRightGripper), 0)
      << "the towel stretched instead of slipping; max stretch " << cloth.max_stretch();
  EXPECT_LT(cloth.max_stretch(), 1.1);
}

// MuJoCo's CG stops at its iteration cap in every step of the world (it never reaches its
// tolerance), so the edges' length limits hold only as well as the cap allows: the jeans hung
// by the waist and shaken as unfurld shakes a hang (2026-12-25: worst edge 1.105 of its rest
// length at 30 iterations, 1.031 at 60) stretch measurably less with more iterations.
TEST(ClothWorld, MoreSolverIterationsStretchAShakenHangLess) {
  const auto shaken_stretch = [](int iterations) {
    ClothParameters parameters;
    parameters.solver_iterations = iterations;
    auto scene = make_scene("jeans_32x32", 4, 1.8, parameters);
    auto& cloth = *scene.cloth;
    pick_up_and_hang(cloth, scene.garment.mesh.desired[0]);
    EXPECT_TRUE(cloth.settle(3.0).ok());
    EXPECT_TRUE(
        shake_held(cloth, kLeftGripper, {.cycles = 4, .amplitude_m = 0.04, .frequency_hz = 3.0})
            .ok());
    EXPECT_EQ(cloth.slipped_count(kLeftGripper), 0);
    return cloth.max_stretch();
  };
  const double at_30 = shaken_stretch(30), at_60 = shaken_stretch(60);
  EXPECT_LT(at_60, 1.05);
  EXPECT_GT(at_30, at_60 + 0.03);
}

}  // namespace
}  // namespace unfurl::world
