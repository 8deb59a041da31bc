// unfurl-identify as a program: a recorded observation sequence replayed through the estimator,
// its JSON, and its refusals. The frames are rendered by the world's camera renderer from our own
// simulation of a finer hand-towel mesh — a test of the tool's plumbing, not of the estimator's
// accuracy (that is measured in the MuJoCo world by unfurl-eval).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/test_support.hpp"
#include "unfurl/estimate/pair_simulation_cache.hpp"
#include "unfurl/eval/observation_file.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/sim/ipm_solver.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/world/camera_render.hpp"
#include "unfurl/world/motion.hpp"

namespace unfurl {
namespace {

using testing_support::require;
using testing_support::source_dir;

testing_support::ToolRun run_identify(const std::string& args) {
  return testing_support::run_tool("unfurl-identify", args, true);
}

// The hand towel held by a corner and its lowest point, spread 0.4 m apart in front of the
// calibration's camera.
eval::ObservationSequence towel_observations() {
  const auto spec = require(garment::load_garment(source_dir() + "/garments/test/hand_towel.yaml"));
  const auto mesh = require(garment::build_garment_mesh_near(spec, 200));
  const auto model = require(sim::ClothModel::create(mesh.mesh, 1.03, "towel"));
  sim::IpmSolver solver(model);
  eval::ObservationSequence sequence;
  sequence.camera =
      require(vision::load_camera_calibration(source_dir() + "/firmware-config/camera.yaml"))
          .stereo.left;
  // Far enough from the camera that the whole hang is in view.
  const Eigen::Vector3d left(0.5, 0.2, 1.45), right(0.5, -0.2, 1.45);
  const int corner = mesh.landmarks.at("top_left");
  auto hang = solver.solve({{corner, left}});
  EXPECT_TRUE(hang.optimal());
  int lowest = 0;
  hang.positions_m.row(2).minCoeff(&lowest);
  auto spread = solver.solve({{corner, left}, {lowest, right}});
  EXPECT_TRUE(spread.optimal());
  const Eigen::Isometry3d parked = world::park_pose(world::kRightGripper);
  const auto frame = [&](const Eigen::Matrix3Xd& x, const Eigen::Isometry3d& l,
                         const Eigen::Isometry3d& r) {
    world::RenderScene scene;
    scene.positions_m = &x;
    scene.triangles = &mesh.mesh.triangles;
    scene.grippers = {l, r};
    return world::render_camera_frame(sequence.camera, scene, {}, 7);
  };
  const Eigen::Isometry3d left_pose = world::pose_from_above(left);
  const Eigen::Isometry3d right_pose = world::pose_from_above(right);
  // Our simulator hangs a one-point grasp as a vertical line (§V), which has no silhouette, so
  // the pick-up frame shows the spread configuration too: the tool only needs a garment below the
  // holding gripper to measure.
  sequence.steps.push_back({eval::StepKind::pick_up,
                            estimate::Gripper::left,
                            frame(spread.positions_m, left_pose, parked),
                            {left_pose, parked},
                            {}});  // no right eye: the height from the left camera alone
  sequence.steps.push_back({eval::StepKind::second_grasp_and_spread,
                            estimate::Gripper::left,
                            frame(spread.positions_m, left_pose, right_pose),
                            {left_pose, right_pose},
                            {}});
  return sequence;
}

TEST(UnfurlIdentify, ReplaysARecordedSequenceAndPrintsThePosterior) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("unfurl-identify-test-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(eval::write_observations((dir / "run").string(), towel_observations()));
  // A second candidate: a towel of a clearly different size.
  std::filesystem::create_directories(dir / "garments");
  std::filesystem::copy_file(source_dir() + "/garments/test/hand_towel.yaml",
                             dir / "garments/hand_towel.yaml");
  std::ofstream(dir / "garments/bath_towel.yaml")
      << "id: bath_towel\ntype: towel\nmeasurements:\n  width_m: 0.70\n  length_m: 1.40\n"
         "desired: [top_left, top_right]\n";
  const auto out =
      run_identify("--candidates " + (dir / "garments").string() + " --observations " +
                   (dir / "run/observations.json").string() +
                   " --top 3 --triangles 120 --json --png " + (dir / "identify.png").string());
  ASSERT_EQ(out.exit_code, 0) << out.out;
  const auto json = nlohmann::json::parse(out.out);
  EXPECT_EQ(json["map"]["article"], "hand_towel");
  EXPECT_GT(json["articles"]["hand_towel"].get<double>(), 0.99);
  EXPECT_EQ(json["top"].size(), 3u);
  EXPECT_EQ(json["heights_m"].size(), 1u);
  EXPECT_GT(json["contour"]["states"].get<int>(), 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "identify.png"));
  ASSERT_TRUE(json["map"]["contour_cost"].is_number()) << json["map"];

  // --state: the MAP state asked about is rank 1 with the MAP's probability and contour cost.
  const std::string map_state =
      "hand_towel:" + std::to_string(json["map"]["left_vertex"].get<int>()) + "," +
      std::to_string(json["map"]["right_vertex"].get<int>());
  const auto asked = run_identify("--candidates " + (dir / "garments").string() +
                                  " --observations " + (dir / "run/observations.json").string() +
                                  " --triangles 120 --json --state " + map_state);
  ASSERT_EQ(asked.exit_code, 0) << asked.out;
  const auto state = nlohmann::json::parse(asked.out)["state"];
  EXPECT_EQ(state["rank"], 1);
  EXPECT_TRUE(state["in_belief"].get<bool>());
  EXPECT_DOUBLE_EQ(state["probability"].get<double>(), json["map"]["probability"].get<double>());
  EXPECT_DOUBLE_EQ(state["contour_cost"].get<double>(), json["map"]["contour_cost"].get<double>());
  EXPECT_EQ(run_identify("--observations x --state hand_towel:3").exit_code, 2);
  const auto unknown = run_identify("--candidates " + (dir / "garments").string() +
                                    " --observations " + (dir / "run/observations.json").string() +
                                    " --triangles 120 --state sweater:1,2");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.out.find("sweater is not among the candidates"), std::string::npos)
      << unknown.out;

  // Refusals name what is wrong.
  const auto missing = run_identify("--candidates " + (dir / "garments").string() +
                                    " --observations " + (dir / "nothing.json").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.out.find("nothing.json"), std::string::npos) << missing.out;
  std::ofstream(dir / "garments/broken.yaml") << "id: broken\ntype: towel\n";
  const auto broken = run_identify("--candidates " + (dir / "garments").string() +
                                   " --observations " + (dir / "run/observations.json").string());
  EXPECT_EQ(broken.exit_code, 1);
  EXPECT_NE(broken.out.find("broken.yaml"), std::string::npos) << broken.out;
  EXPECT_EQ(run_identify("--top 0 --observations x").exit_code, 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace unfurl
