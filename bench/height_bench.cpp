// How well the head camera measures a one-gripper hang's height (§IV-B) where unfurld hangs the
// garment, against the world's truth, with the place beside the table the estimator was fitted
// in before 2026-12-22 (eval's `--hang beside-table`) as the reference in the same run. Readings:
// estimate::observe_height_reading's two — the single camera's (vision::measure_hanging_height:
// the lowest mask pixels back-projected onto the gripper's vertical plane facing the camera) and
// the two eyes' lowest tip triangulated (vision::locate_lowest_point) — and the estimator's
// reading, their mean (estimate::HeightReading::height_m). Looking down at a hang, the first
// reads long (the lowest pixel lies in front of the plane), the second short (the lowest point in
// space is hidden behind the cloth; the lowest of every lower-edge tip triangulated was tried on
// 2026-12-22 and read no better). Mean error, spread and worst case.
//
//   build/bench/height_bench [--layouts 3]
//
// Each hang: the world garment (seed 3) laid flat at one of `layouts` yaws, picked up by a
// landmark, carried to the hang point and settled; truth = gripper height − lowest vertex.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/daemon_config.hpp"
#include "unfurl/estimate/observation.hpp"
#include "unfurl/eval/world_sequence.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/world/camera_render.hpp"
#include "unfurl/world/cloth_world.hpp"
#include "unfurl/world/motion.hpp"
#include "unfurl/world/world_garment.hpp"

namespace {

using namespace unfurl;

struct Geometry {
  std::string name;
  vision::StereoRig cameras;  // both eyes looking at the hang
  Eigen::Vector3d hang_m;     // the holding gripper, world frame
  world::TableBox table;
};

struct Reading {
  double truth_m = 0, single_m = NAN, stereo_m = NAN, estimator_m = NAN;
};

Reading hang_and_read(const garment::GarmentSpec& spec, const std::string& landmark, double yaw,
                      const Geometry& g) {
  auto garment = world::make_world_garment(spec, 3);
  if (!garment) {
    std::fprintf(stderr, "%s\n", garment.error().message.c_str());
    std::exit(1);
  }
  const world::ClothParameters parameters;
  const double radius_m =
      parameters.sphere_radius_per_edge * world::mean_edge_length_m(garment->mesh.mesh);
  const Eigen::Vector2d on_table(g.table.centre_m.x() - g.table.half_size_m.x() + 0.35, 0.0);
  auto cloth = world::ClothWorld::create(
      garment->mesh.mesh, world::layout_flat(garment->mesh, g.table, radius_m, on_table, yaw),
      parameters, g.table);
  if (!cloth) {
    std::fprintf(stderr, "%s\n", cloth.error().message.c_str());
    std::exit(1);
  }
  world::ClothWorld& c = **cloth;
  (void)c.settle(2.0);
  const int v = garment->mesh.landmarks.at(landmark);
  const Eigen::Vector3d p = c.positions_m().col(v);
  (void)world::move_gripper(c, 0, world::pose_from_above(p + Eigen::Vector3d(0, 0, 0.1)), 2.0);
  (void)world::move_gripper(c, 0, world::pose_from_above(p));
  c.close_gripper(0);
  (void)world::move_gripper(c, 0, world::pose_from_above({p.x(), p.y(), g.hang_m.z() + 0.1}));
  (void)world::move_gripper(c, 0, world::pose_from_above(g.hang_m));
  (void)world::move_gripper(c, 1, world::park_pose(1));
  (void)c.settle(6.0);
  const Eigen::Matrix3Xd x = c.positions_m();
  const Eigen::Vector3d grip = c.gripper_pose(0).translation();
  Reading r;
  r.truth_m = grip.z() - x.row(2).minCoeff();
  const auto scene = world::scene_of(c, x);
  const std::array<Eigen::Isometry3d, 1> others{c.gripper_pose(1)};
  const auto reading = estimate::observe_height_reading(
      {g.cameras.left, world::render_camera_frame(g.cameras.left, scene, {}, 7), g.cameras.right,
       world::render_camera_frame(g.cameras.right, scene, {}, 8)},
      c.gripper_pose(0), others);
  if (reading) {
    r.single_m = reading->single.height_m;
    if (reading->stereo_height_m) r.stereo_m = *reading->stereo_height_m;
    r.estimator_m = reading->height_m();
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int layouts = 3;
  for (int k = 1; k + 1 < argc; ++k) {
    if (std::strcmp(argv[k], "--layouts") == 0) layouts = std::atoi(argv[k + 1]);
  }
  const std::string source =
      std::getenv("UNFURL_SOURCE_DIR") ? std::getenv("UNFURL_SOURCE_DIR") : ".";
  const auto config = daemon::load_daemon_config(source + "/firmware-config/unfurld.yaml");
  const auto robot = robot::load_robot_model(source + "/firmware-config/pr2.yaml");
  const auto calibration = vision::load_camera_calibration(source + "/firmware-config/camera.yaml");
  if (!config || !robot || !calibration) {
    std::fprintf(stderr, "height_bench: cannot load firmware-config (run from the repository)\n");
    return 1;
  }
  world::TableBox table;
  table.centre_m = robot->table.pose.translation();
  table.half_size_m = robot->table.half_extents_m;
  // Both places as eval's world sequences set them up (unfurld's from its hang: section, the
  // base backed off), each with both eyes looking at the heights' target.
  const auto geometry = [&](const char* name, const eval::WorldSequenceSettings& settings) {
    const robot::RobotModel placed = robot->with_base_at(settings.base_travel_m, 0.0);
    auto cameras =
        eval::head_cameras_looking_at(placed, calibration->stereo, settings.view_target_m);
    if (!cameras) {
      std::fprintf(stderr, "head: %s\n", cameras.error().message.c_str());
      std::exit(1);
    }
    return Geometry{
        name, *cameras,
        Eigen::Vector3d(settings.scene.hang_x_m, settings.scene.hang_y_m, settings.scene.hang_z_m),
        table};
  };
  const std::vector<Geometry> geometries = {
      geometry("unfurld (hang.point_m)", eval::settings_at_daemon_hang(config->hang, *robot)),
      geometry("beside the table (reference)", eval::WorldSequenceSettings{})};
  struct Hold {
    const char* garment;
    const char* landmark;
  };
  const Hold holds[] = {
      {"tshirt_m", "right_cuff"}, {"tshirt_m", "left_hem"}, {"hand_towel", "top_left"}};
  std::printf(
      "| geometry | garment | held by | layout yaw | truth (m) | single camera (m) | "
      "stereo lowest tip (m) | the estimator's, their mean (m) |\n"
      "|---|---|---|---|---|---|---|---|\n");
  for (const Geometry& g : geometries) {
    std::vector<double> single_errors, stereo_errors, mean_errors;
    for (const Hold& hold : holds) {
      const auto spec = garment::load_garment(source + "/garments/test/" + hold.garment + ".yaml");
      if (!spec) {
        std::fprintf(stderr, "%s\n", spec.error().message.c_str());
        return 1;
      }
      for (int k = 0; k < layouts; ++k) {
        const double yaw = 0.8 * k;
        const Reading r = hang_and_read(*spec, hold.landmark, yaw, g);
        std::printf("| %s | %s | %s | %.1f | %.3f | %.3f | %.3f | %.3f |\n", g.name.c_str(),
                    hold.garment, hold.landmark, yaw, r.truth_m, r.single_m, r.stereo_m,
                    r.estimator_m);
        std::fflush(stdout);
        if (std::isfinite(r.single_m)) single_errors.push_back(r.single_m - r.truth_m);
        if (std::isfinite(r.stereo_m)) stereo_errors.push_back(r.stereo_m - r.truth_m);
        if (std::isfinite(r.estimator_m)) mean_errors.push_back(r.estimator_m - r.truth_m);
      }
    }
    // Mean error, its spread (what σ_h must cover once μ takes the mean) and the worst.
    const auto summary = [](const char* what, const std::vector<double>& e) {
      double sum = 0, sum_sq = 0, worst = 0;
      for (double x : e) {
        sum += x;
        sum_sq += x * x;
        worst = std::max(worst, std::abs(x));
      }
      const double n = double(e.size()), mean = e.empty() ? NAN : sum / n;
      const double sd = e.empty() ? NAN : std::sqrt(std::max(0.0, sum_sq / n - mean * mean));
      return cat(what, " ", mean >= 0 ? "+" : "", std::lround(mean * 1000), " mm mean error, sd ",
                 std::lround(sd * 1000), " mm, worst ", std::lround(worst * 1000), " mm (",
                 e.size(), " read)");
    };
    std::printf("\n%s: %s; %s; %s\n\n", g.name.c_str(),
                summary("single camera", single_errors).c_str(),
                summary("stereo lowest tip", stereo_errors).c_str(),
                summary("the estimator's reading", mean_errors).c_str());
  }
  return 0;
}
