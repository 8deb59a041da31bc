// Which state is held (held_state_match.hpp): the small towel hung by our simulator at fixed
// grippers and seen through the head camera; the match starts from an intended pair one vertex
// ~10 cm off the held one, and from the held pair itself.
#include "unfurl/plan/held_state_match.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test_articles.hpp"
#include "test_meshes.hpp"
#include "unfurl/estimate/pair_simulation_cache.hpp"
#include "unfurl/sim/cloth_model.hpp"
#include "unfurl/sim/ipm_solver.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/silhouette.hpp"

namespace unfurl::plan {
namespace {

using testing::pr2;
using testing::require;
using testing::small_towel;

class HeldStateMatchTest : public ::testing::Test {
 protected:
  static constexpr double kSeparation_m = 0.2;
  const Eigen::Vector3d left_m{0.30, 0.10, 1.30}, right_m{0.30, -0.10, 1.30};

  void SetUp() override {
    const auto& towel = small_towel();
    held_ = {towel.landmark("top_left"), towel.landmark("top_right")};
    const auto calibration = require(
        vision::load_camera_calibration(testing::source_dir() + "/firmware-config/camera.yaml"));
    camera_ = calibration.stereo.left;
    const robot::RobotModel& robot = pr2();
    const auto angles = require(robot.head_angles_to_look_at(
        (left_m + right_m) / 2 - Eigen::Vector3d(0, 0, 0.2), robot::StereoEye::left));
    camera_.world_from_camera =
        robot.head_camera_pose(angles.pan_rad, angles.tilt_rad, robot::StereoEye::left);
    model_ = std::make_unique<sim::ClothModel>(
        require(sim::ClothModel::create(towel.garment.mesh, 1.03)));
  }

  std::optional<Eigen::Matrix3Xd> placed(GraspState s) const {
    sim::IpmSolver solver(*model_);
    const sim::PairRecord r = sim::simulate_pair(solver, s.left, s.right, kSeparation_m);
    if (r.status != sim::SolveStatus::optimal) return std::nullopt;
    estimate::PairSimulation simulation;
    simulation.status = r.status;
    simulation.separation_m = kSeparation_m;
    simulation.positions_m = Eigen::Map<const Eigen::Matrix3Xf>(
        r.positions_m.data(), 3, Eigen::Index(r.positions_m.size() / 3));
    return estimate::place_pair_configuration(simulation, s.left, s.right, left_m, right_m);
  }

  HeldStateMatch match(GraspState intended) const {
    const auto& towel = small_towel();
    const cv::Mat1b seen =
        vision::render_silhouette(camera_, *placed(held_), towel.garment.mesh.triangles);
    return require(match_held_state(camera_, intended, towel.geodesic_m,
                                    towel.garment.mesh.triangles, seen,
                                    [this](GraspState s) { return placed(s); }));
  }

  GraspState held_;
  vision::PinholeCamera camera_;
  std::unique_ptr<sim::ClothModel> model_;
};

TEST_F(HeldStateMatchTest, AnIntendedPairOffByAVertexGivesWayToTheHeldOne) {
  const auto& towel = small_towel();
  // The vertex nearest 10 cm from the held left corner, down the left side.
  int down_side = -1;
  double best = 1e9;
  for (int v = 0; v < int(towel.geodesic_m.rows()); ++v) {
    const double miss =
        std::abs(towel.geodesic_m(held_.left, v) - 0.10) - 0.5 * towel.geodesic_m(held_.right, v);
    if (miss < best) best = miss, down_side = v;
  }
  const HeldStateMatch m = match({down_side, held_.right});
  EXPECT_EQ(m.best().state, held_) << "best (" << m.best().state.left << ", "
                                   << m.best().state.right << ") overlap " << m.best().overlap;
  EXPECT_DOUBLE_EQ(m.best().overlap, 1.0);
  EXPECT_LT(m.intended_overlap, 0.97);
}

TEST_F(HeldStateMatchTest, TheHeldPairStandsAndBadInputIsRefused) {
  const auto& towel = small_towel();
  const HeldStateMatch m = match(held_);
  EXPECT_EQ(m.best().state, held_);
  EXPECT_DOUBLE_EQ(m.intended_overlap, 1.0);
  for (size_t k = 1; k < m.candidates.size(); ++k) {
    EXPECT_LE(m.candidates[k].score, m.candidates[k - 1].score);
  }
  const cv::Mat1b empty = cv::Mat1b::zeros(camera_.height, camera_.width);
  const auto hang = [this](GraspState s) { return placed(s); };
  EXPECT_FALSE(match_held_state(camera_, held_, towel.geodesic_m, towel.garment.mesh.triangles,
                                empty, hang));
  const cv::Mat1b seen =
      vision::render_silhouette(camera_, *placed(held_), towel.garment.mesh.triangles);
  EXPECT_FALSE(match_held_state(camera_, {held_.left, held_.left}, towel.geodesic_m,
                                towel.garment.mesh.triangles, seen, hang));
  const auto none = [](GraspState) { return std::optional<Eigen::Matrix3Xd>(); };
  EXPECT_FALSE(
      match_held_state(camera_, held_, towel.geodesic_m, towel.garment.mesh.triangles, seen, none));
}

}  // namespace
}  // namespace unfurl::plan
