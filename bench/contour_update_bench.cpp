// The full §IV-C contour update (issue #4 §5): every live grasp state of every candidate article,
// simulations included, on the 2-thread solver pool, from a real disambiguation sequence in the
// world (pick up, 2 lowest-point regrasps, spread). Timed cold (an empty simulation cache: every
// pair simulated now) and warm (the same update again, every simulation cached: what a daemon
// with precomputed separations pays). Target: ≤ 2 s for 7 candidates.
//
//   build/bench/contour_update_bench [--candidates garments/test] [--garment tshirt_m]
//       [--seed 1] [--estimator firmware-config/estimator.yaml]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "unfurl/core/allocator.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/estimate/candidate_set.hpp"
#include "unfurl/estimate/estimator_config.hpp"
#include "unfurl/eval/disambiguation.hpp"
#include "unfurl/eval/world_sequence.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"

namespace {

using namespace unfurl;

int fail(const std::string& message) {
  std::fprintf(stderr, "contour_update_bench: %s\n", message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  unfurl::keep_freed_heap_memory();  // many predicted contours: core/allocator.hpp
  std::string dir = "garments/test", garment_id = "tshirt_m",
              estimator_path = "firmware-config/estimator.yaml";
  std::uint64_t seed = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--candidates")
      dir = argv[i + 1];
    else if (flag == "--garment")
      garment_id = argv[i + 1];
    else if (flag == "--seed")
      seed = std::stoull(argv[i + 1]);
    else if (flag == "--estimator")
      estimator_path = argv[i + 1];
    else
      return fail("unknown option " + flag);
  }
  auto specs = garment::load_garment_dir(dir);
  if (!specs) return fail(specs.error().message);
  const auto truth =
      std::find_if(specs->begin(), specs->end(), [&](const auto& s) { return s.id == garment_id; });
  if (truth == specs->end()) return fail("no garment " + garment_id + " in " + dir);
  estimate::EstimatorParameters parameters;
  std::string parameters_note = "placeholder parameters";
  if (std::filesystem::exists(estimator_path)) {
    auto config = estimate::load_estimator_config(estimator_path);
    if (!config) return fail(config.error().message);
    parameters = config->parameters;
    parameters_note = "parameters of " + estimator_path;
  }
  auto calibration = vision::load_camera_calibration("firmware-config/camera.yaml");
  if (!calibration) return fail(calibration.error().message);
  auto robot = robot::load_robot_model("firmware-config/pr2.yaml");
  if (!robot) return fail(robot.error().message);
  const eval::WorldSequenceSettings settings;
  auto cameras = eval::sequence_cameras(*robot, calibration->stereo, settings);
  if (!cameras) return fail(cameras.error().message);

  ThreadPool pool(2);
  auto candidates = estimate::build_candidates(*specs, pool);
  if (!candidates) return fail(candidates.error().message);
  auto sequences = eval::run_world_sequences(std::span(&*truth, 1), 1, seed, *cameras, settings, 1);
  if (!sequences[0]) return fail("world: " + sequences[0].error().message);

  estimate::PairSimulationCache cache;
  const auto cold = eval::score_sequence(*sequences[0], *candidates, parameters, cache, pool);
  if (!cold.failure.empty()) return fail("estimator: " + cold.failure);
  const auto warm = eval::score_sequence(*sequences[0], *candidates, parameters, cache, pool);
  std::printf("contour update, %zu candidate articles, world sequence %s seed %llu, %s\n",
              candidates->size(), garment_id.c_str(), static_cast<unsigned long long>(seed),
              parameters_note.c_str());
  std::printf("  live states scored: %zu (%zu distinct pairs), separation %.2f m\n",
              cold.contour.states, cold.contour.pairs, cold.contour.simulated_separation_m);
  std::printf("  cold (every pair simulated now, %zu simulations): %.2f s on 2 threads\n",
              cold.contour.simulated, cold.contour.wall_ms / 1000);
  std::printf("  warm (%zu simulations, the rest cached): %.3f s on 2 threads (target <= 2 s)\n",
              warm.contour.simulated, warm.contour.wall_ms / 1000);
  std::printf("  cold/warm ratio: %.1fx; MAP %s, article %s, grasp error %.3f m\n",
              cold.contour.wall_ms / std::max(1e-9, warm.contour.wall_ms),
              (*candidates)[cold.map_article].id.c_str(), cold.article_correct ? "right" : "wrong",
              cold.grasp_error_m);
  return 0;
}
