// unfurl-world: the simulated world the daemon is tested against (issue #3 §3).
//
//   unfurl-world scene --garment garments/test/tshirt_m.yaml --seed 3
//       --script pick-up,grasp-lowest,grasp-lowest,spread,lay-down --png out/scene.png
//       [--truth out/scene-truth.jsonl] [--calibration firmware-config/camera.yaml]
//
// `scene` crumples the garment on the table (seeded), runs the scripted steps, and writes the
// left head camera's view after each step side by side in one PNG, and the ground truth (which
// garment points each gripper holds) as one JSON line per step.
//
//   unfurl-world serve --garment garments/test/tshirt_m.yaml --seed 3 --bus /run/unfurl/can.sock
//       --camera /run/unfurl/camera.sock [--truth truth.json] [--robot firmware-config/pr2.yaml]
//       [--calibration firmware-config/camera.yaml] [--duration-s 60] [--fast]
//
// `serve` is the hardware-in-the-loop stub: it crumples the garment, listens on the two sockets,
// prints one JSON line {"ready":true,...} on stdout, and then plays the drives (CAN protocol on
// the bus socket), the grippers and the head cameras until the bus client leaves, the duration
// passes or it gets SIGTERM/SIGINT. The ground truth goes only to --truth.
//
// Exit status: 0 on success, 1 on a failed step or bad input (message on stderr), 2 on usage.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/vision/render.hpp"
#include "unfurl/world/camera_render.hpp"
#include "unfurl/world/ground_truth.hpp"
#include "unfurl/world/motion.hpp"
#include "unfurl/world/scene_script.hpp"
#include "unfurl/world/served_world.hpp"
#include "unfurl/world/world_garment.hpp"

namespace {

using namespace unfurl;
using namespace unfurl::world;

int fail(const std::string& message) {
  std::cerr << "unfurl-world: " << message << '\n';
  return 1;
}

cv::Mat3b captioned(const cv::Mat3b& frame, const std::string& caption) {
  cv::Mat3b small;
  cv::resize(frame, small, cv::Size(frame.cols / 2, frame.rows / 2), 0, 0, cv::INTER_AREA);
  cv::putText(small, caption, {6, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1,
              cv::LINE_AA);
  return small;
}

struct SceneArgs {
  std::string garment, script, png, truth, calibration = "firmware-config/camera.yaml";
  std::uint64_t seed = 1;
};

int run_scene(const SceneArgs& args) {
  auto spec = garment::load_garment(args.garment);
  if (!spec) return fail(spec.error().message);
  auto steps = parse_script(args.script);
  if (!steps) return fail(steps.error().message);
  auto calibration = vision::load_camera_calibration(args.calibration);
  if (!calibration) return fail(calibration.error().message);
  auto garment = make_world_garment(*spec, args.seed);
  if (!garment) return fail(garment.error().message);

  const auto wall_start = std::chrono::steady_clock::now();
  TableBox table;
  ClothParameters parameters;
  const double radius_m =
      parameters.sphere_radius_per_edge * mean_edge_length_m(garment->mesh.mesh);
  auto cloth = ClothWorld::create(
      garment->mesh.mesh,
      layout_flat(garment->mesh, table, radius_m, table.centre_m.head<2>(), 1.6 + args.seed % 7),
      parameters, table);
  if (!cloth) return fail(cloth.error().message);
  ClothWorld& world = **cloth;
  for (int g : {kLeftGripper, kRightGripper}) world.set_gripper_pose(g, park_pose(g));
  std::cerr << "unfurl-world: crumpling " << spec->id << " (seed " << args.seed << ")\n";
  if (auto s = crumple(world, args.seed); !s) return fail(s.error().message);

  std::vector<cv::Mat3b> views;
  std::string truth_lines;
  auto capture = [&](const std::string& caption) {
    const Eigen::Matrix3Xd x = world.positions_m();
    views.push_back(captioned(render_camera_frame(calibration->stereo.left, scene_of(world, x), {},
                                                  args.seed * 1000 + views.size()),
                              caption));
    truth_lines += cat("{\"step\":\"", caption,
                       "\",\"truth\":", to_json(ground_truth(world, *garment)), "}\n");
  };
  capture("crumpled");
  for (std::size_t k = 0; k < steps->size(); ++k) {
    const std::string name(to_string((*steps)[k]));
    std::cerr << "unfurl-world: step " << k + 1 << "/" << steps->size() << " " << name << "\n";
    if (auto s = run_step(world, (*steps)[k]); !s) {
      capture(name + " (failed)");
      cv::Mat3b sheet;
      cv::hconcat(views, sheet);
      (void)vision::write_png(args.png, sheet);
      return fail(cat("step ", k + 1, " (", name, "): ", s.error().message));
    }
    capture(name);
  }
  cv::Mat3b sheet;
  cv::hconcat(views, sheet);
  if (auto s = vision::write_png(args.png, sheet); !s) return fail(s.error().message);
  if (!args.truth.empty()) {
    if (auto s = write_file_atomic(args.truth, truth_lines); !s) return fail(s.error().message);
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::cout << cat("{\"garment\":\"", spec->id, "\",\"seed\":", args.seed,
                   ",\"world_vertices\":", world.mesh().vertex_count(),
                   ",\"simulated_s\":", world.time_s(), ",\"wall_s\":", wall_s,
                   ",\"max_stretch\":", world.max_stretch(), ",\"png\":\"", args.png, "\"}\n");
  return 0;
}

struct ServeArgs {
  std::string garment, robot = "firmware-config/pr2.yaml",
                       calibration = "firmware-config/camera.yaml";
  std::uint64_t seed = 1;
  ServeOptions options;
  bool fast = false;
};

std::atomic<bool> stop_requested{false};

int run_serve(ServeArgs args) {
  auto spec = garment::load_garment(args.garment);
  if (!spec) return fail(spec.error().message);
  auto robot = robot::load_robot_model(args.robot);
  if (!robot) return fail(robot.error().message);
  auto calibration = vision::load_camera_calibration(args.calibration);
  if (!calibration) return fail(calibration.error().message);
  auto garment = make_world_garment(*spec, args.seed);
  if (!garment) return fail(garment.error().message);
  args.options.real_time = !args.fast;
  auto world = ServedWorld::create(*garment, *robot, calibration->stereo, args.seed, args.options);
  if (!world) return fail(world.error().message);
  std::signal(SIGTERM, [](int) { stop_requested = true; });
  std::signal(SIGINT, [](int) { stop_requested = true; });
  std::cout << cat("{\"ready\":true,\"garment\":\"", spec->id, "\",\"seed\":", args.seed,
                   ",\"bus\":\"", args.options.bus_path, "\",\"camera\":\"",
                   args.options.camera_path, "\"}")
            << std::endl;
  if (auto s = (*world)->run([] { return !stop_requested.load(); }); !s) {
    return fail(s.error().message);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"unfurl-world: the simulated world (MuJoCo cloth, table, grippers, head camera)"};
  app.require_subcommand(1);
  SceneArgs scene;
  auto* scene_cmd = app.add_subcommand("scene", "run a scripted sequence and save camera views");
  scene_cmd->add_option("--garment", scene.garment, "garment file (YAML)")->required();
  scene_cmd->add_option("--seed", scene.seed, "seed for the world garment, crumpling and noise");
  scene_cmd
      ->add_option("--script", scene.script,
                   "comma-separated steps: pick-up, grasp-lowest, spread, lay-down")
      ->required();
  scene_cmd->add_option("--png", scene.png, "camera views after each step")->required();
  scene_cmd->add_option("--truth", scene.truth, "ground truth, one JSON line per step");
  scene_cmd->add_option("--calibration", scene.calibration, "camera calibration (YAML)");
  ServeArgs serve;
  auto* serve_cmd = app.add_subcommand("serve", "play the robot, cameras and garment for unfurld");
  serve_cmd->add_option("--garment", serve.garment, "garment file (YAML)")->required();
  serve_cmd->add_option("--seed", serve.seed, "seed for the world garment, crumpling and noise");
  serve_cmd->add_option("--bus", serve.options.bus_path, "CAN loopback socket path")->required();
  serve_cmd->add_option("--camera", serve.options.camera_path, "camera stream socket path")
      ->required();
  serve_cmd->add_option("--truth", serve.options.truth_path, "ground-truth JSON file");
  serve_cmd->add_option("--robot", serve.robot, "robot model (YAML)");
  serve_cmd->add_option("--calibration", serve.calibration, "camera calibration (YAML)");
  serve_cmd->add_option("--duration-s", serve.options.duration_s, "stop after this simulated time");
  serve_cmd->add_flag("--fast", serve.fast, "run as fast as possible, not paced to the wall clock");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (*scene_cmd) return run_scene(scene);
  if (*serve_cmd) return run_serve(serve);
  return 2;
}
