// The world's speed and stability (issue #3 targets): a whole disambiguation sequence — pick up,
// three lowest-point regrasps, the two-point view — timed on one core, and how often the physics
// fails over many seeded runs. The reference is the simulated time itself: the ratio printed is
// simulated seconds per wall second.
//
//   build/bench/world_bench [--runs 7] [--garments garments/test] [--timestep-ms 2]
//                           [--iterations 30]
//
// A run fails when MuJoCo becomes unstable or a step cannot be made (a grasp closing on nothing);
// both are counted and listed, never hidden.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/world/cloth_world.hpp"
#include "unfurl/world/motion.hpp"
#include "unfurl/world/scene_script.hpp"
#include "unfurl/world/world_garment.hpp"

namespace {

using namespace unfurl;
using namespace unfurl::world;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(p * (values.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 7;
  std::string dir = "garments/test";
  ClothParameters parameters;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--runs") {
      runs = std::atoi(argv[i + 1]);
    } else if (flag == "--garments") {
      dir = argv[i + 1];
    } else if (flag == "--iterations") {
      parameters.solver_iterations = std::atoi(argv[i + 1]);
    } else if (flag == "--timestep-ms") {
      parameters.timestep_s = std::atof(argv[i + 1]) / 1000;
    } else {
      std::fprintf(stderr, "world_bench: unknown option %s\n", flag.c_str());
      return 2;
    }
  }
  auto specs = garment::load_garment_dir(dir);
  if (!specs) {
    std::fprintf(stderr, "world_bench: %s\n", specs.error().message.c_str());
    return 1;
  }
  const std::vector<SceneStep> sequence = {SceneStep::pick_up, SceneStep::grasp_lowest,
                                           SceneStep::grasp_lowest, SceneStep::grasp_lowest,
                                           SceneStep::spread};
  std::vector<double> sequence_wall_s, simulated_s, crumple_wall_s;
  double worst_stretch = 1;
  int unstable = 0, step_failures = 0, slipped_vertices = 0;
  for (int run = 0; run < runs; ++run) {
    const auto& spec = (*specs)[run % specs->size()];
    const std::uint64_t seed = 1000 + run;
    auto garment = make_world_garment(spec, seed);
    if (!garment) {
      std::fprintf(stderr, "world_bench: %s\n", garment.error().message.c_str());
      return 1;
    }
    TableBox table;
    const double radius_m =
        parameters.sphere_radius_per_edge * mean_edge_length_m(garment->mesh.mesh);
    auto cloth = ClothWorld::create(
        garment->mesh.mesh,
        layout_flat(garment->mesh, table, radius_m, table.centre_m.head<2>(), 1.6 + run % 7),
        parameters, table);
    if (!cloth) {
      std::fprintf(stderr, "world_bench: %s\n", cloth.error().message.c_str());
      return 1;
    }
    ClothWorld& world = **cloth;
    // The cloth's spheres keep it from passing through itself, and make each layer as thick as
    // they are across.
    char cloth_size[64];
    std::snprintf(cloth_size, sizeof cloth_size, "%d vertices (spheres %.1f cm across)",
                  world.mesh().vertex_count(), 200 * world.sphere_radius_m());
    for (int g : {kLeftGripper, kRightGripper}) world.set_gripper_pose(g, park_pose(g));
    const auto crumple_start = std::chrono::steady_clock::now();
    if (auto s = crumple(world, seed); !s) {
      ++unstable;
      std::printf("run %d %s %s seed %llu: crumpling failed: %s\n", run, spec.id.c_str(),
                  cloth_size, static_cast<unsigned long long>(seed), s.error().message.c_str());
      continue;
    }
    crumple_wall_s.push_back(seconds_since(crumple_start));
    const double sim_start_s = world.time_s();
    const auto start = std::chrono::steady_clock::now();
    std::string failure, hang_depths;
    for (SceneStep step : sequence) {
      if (auto s = run_step(world, step); !s) {
        failure = std::string(to_string(step)) + ": " + s.error().message;
        break;
      }
      worst_stretch = std::max(worst_stretch, world.max_stretch());
      if (step != SceneStep::spread) {
        // How far the one-gripper hang reaches below its gripper: cloth caught in its own folds
        // hangs shorter.
        for (int g : {kLeftGripper, kRightGripper}) {
          if (world.grasp(g).vertices.empty()) continue;
          const double depth_m =
              world.gripper_pose(g).translation().z() - world.positions_m().row(2).minCoeff();
          char text[16];
          std::snprintf(text, sizeof text, " %.2f", depth_m);
          hang_depths += text;
        }
      }
    }
    slipped_vertices += world.slipped_count(kLeftGripper) + world.slipped_count(kRightGripper);
    const double wall_s = seconds_since(start);
    if (!failure.empty()) {
      const bool physics = failure.find("unstable") != std::string::npos;
      (physics ? unstable : step_failures) += 1;
      std::printf("run %d %s %s seed %llu: %s\n", run, spec.id.c_str(), cloth_size,
                  static_cast<unsigned long long>(seed), failure.c_str());
      continue;
    }
    sequence_wall_s.push_back(wall_s);
    simulated_s.push_back(world.time_s() - sim_start_s);
    std::printf(
        "run %d %-16s %s: sequence %.1f s simulated in %.1f s wall (%.2fx real time), stretch "
        "%.3f, one-gripper hangs%s m deep\n",
        run, spec.id.c_str(), cloth_size, simulated_s.back(), wall_s, simulated_s.back() / wall_s,
        world.max_stretch(), hang_depths.c_str());
    std::fflush(stdout);
  }
  double total_sim = 0, total_wall = 0;
  for (std::size_t k = 0; k < sequence_wall_s.size(); ++k) {
    total_sim += simulated_s[k];
    total_wall += sequence_wall_s[k];
  }
  std::printf(
      "\nworld: %d runs, %zu complete sequences (pick-up, 3 lowest-point regrasps, "
      "two-point view)\n",
      runs, sequence_wall_s.size());
  std::printf("  sequence wall time: median %.1f s, p90 %.1f s, max %.1f s (target <= 10 s)\n",
              percentile(sequence_wall_s, 0.5), percentile(sequence_wall_s, 0.9),
              percentile(sequence_wall_s, 1.0));
  std::printf("  simulated per wall second: %.2f; crumpling (not in the sequence) median %.1f s\n",
              total_wall > 0 ? total_sim / total_wall : 0.0, percentile(crumple_wall_s, 0.5));
  std::printf(
      "  unstable physics: %d, steps that could not be made: %d, worst stretch %.3f, "
      "vertices slipped out of a gripper: %d\n",
      unstable, step_failures, worst_stretch, slipped_vertices);
  return 0;
}
