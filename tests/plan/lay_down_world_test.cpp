// The lay-down model against the world's independent cloth engine (MuJoCo particles, not the
// planner's simulator): the small towel held by two vertices in the world is laid down along the
// planner's lay-down motion, the world's head camera frame is segmented, and the next pair is
// located on it (Fig. 8). The world's own vertex positions are the truth: the model must predict
// where the cloth lands well enough for the jaws (1.2–1.5 cm half-width) to catch the next pair.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_articles.hpp"
#include "test_meshes.hpp"
#include "unfurl/plan/grasp_targets.hpp"
#include "unfurl/plan/lay_down.hpp"
#include "unfurl/plan/lay_down_motion.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/segmentation.hpp"
#include "unfurl/world/camera_render.hpp"
#include "unfurl/world/cloth_world.hpp"
#include "unfurl/world/motion.hpp"
#include "world_lay_down.hpp"

namespace unfurl::plan {
namespace {

using testing::LaidInWorld;
using testing::lay_down_in_world;
using testing::require;
using testing::small_towel;

TEST(LayDownInWorld, TheTowelByItsTopCornersLandsWhereTheModelSaysAndItsBottomCornersAreFound) {
  const auto& towel = small_towel();
  const GraspState held{towel.landmark("top_left"), towel.landmark("top_right")};
  const GraspState next{towel.landmark("bottom_left"), towel.landmark("bottom_right")};
  const LaidInWorld laid = lay_down_in_world(held);

  // Where the world's cloth lies against the model, over every vertex (the top view).
  std::vector<double> off_m;
  for (Eigen::Index v = 0; v < laid.positions_m.cols(); ++v) {
    off_m.push_back(
        (laid.positions_m.col(v).head<2>() - laid.predicted.positions_m.col(v).head<2>()).norm());
  }
  const Eigen::Vector3d mean_shift =
      (laid.positions_m - laid.predicted.positions_m).rowwise().mean();
  std::sort(off_m.begin(), off_m.end());
  const double median_m = off_m[off_m.size() / 2];
  // Measured: median 2.6 cm, at most 4.3 cm, the mean shift 2.6 cm towards the robot (the hang
  // touches down 2 cm early: the grippers let go release_height_m above the table) and 2.4 cm up
  // (the world's particle cloth is that thick).
  EXPECT_LT(median_m, 0.04) << "mean shift " << mean_shift.transpose();
  EXPECT_LT(off_m.back(), 0.08);

  const cv::Mat1b mask = vision::segment_garment(laid.frame, {}, {});
  const LocatedGrasps found =
      require(locate_grasp_targets(laid.camera, laid.table, laid.predicted,
                                   towel.garment.mesh.triangles, mask, next, GraspParameters{}));
  // The jaws closed where the next pair was found catch it: the paper's success test, a caught
  // vertex within 5 cm of the one meant (on the garment). Measured: the grasp points 1.2 and
  // 1.5 cm from the world's vertices, the seen outline points 2.2 and 2.4 cm.
  world::ClothWorld& w = *laid.world;
  for (int g = 0; g < 2; ++g) {
    const LocatedGrasp& target = g == 0 ? found.left : found.right;
    const Eigen::Vector3d truth = laid.positions_m.col(target.vertex);
    EXPECT_LT((target.point_m.head<2>() - truth.head<2>()).norm(), 0.03) << target.vertex;
    Eigen::Isometry3d above = target.pose;
    above.translation().z() += 0.1;
    ASSERT_TRUE(world::move_gripper(w, g, above, 1.0).ok());
    ASSERT_TRUE(world::move_gripper(w, g, target.pose, 0.3).ok());
    const world::Grasp caught = w.close_gripper(g);
    ASSERT_FALSE(caught.vertices.empty()) << "gripper " << g << " closed on nothing";
    double nearest_m = 1e9;
    for (int v : caught.vertices) {
      nearest_m = std::min(nearest_m, towel.geodesic_m(target.vertex, v));
    }
    EXPECT_LT(nearest_m, 0.05) << "gripper " << g << " caught " << caught.vertices.size()
                               << " vertices, the nearest " << nearest_m << " m from vertex "
                               << target.vertex;
  }
}

}  // namespace
}  // namespace unfurl::plan
