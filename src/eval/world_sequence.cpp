#include "unfurl/eval/world_sequence.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "unfurl/core/strings.hpp"
#include "unfurl/estimate/observation.hpp"
#include "unfurl/world/cloth_world.hpp"
#include "unfurl/world/motion.hpp"
#include "unfurl/world/world_garment.hpp"

namespace unfurl::eval {

namespace {

int holder_of(const world::ClothWorld& world) {
  for (int g : {world::kLeftGripper, world::kRightGripper}) {
    if (!world.grasp(g).vertices.empty()) return g;
  }
  return -1;
}

estimate::Gripper side_of(int gripper) {
  return gripper == world::kLeftGripper ? estimate::Gripper::left : estimate::Gripper::right;
}

// Where the right gripper closes for `below`: the cloth vertex nearest the point depth_m below
// the left gripper; for the cloth's edge, of the vertices within 2 cm of that height the one
// farthest towards the right gripper's side (against the spread axis, which points right to
// left); for the side extreme, the same of the vertices at least 0.1 m below the left gripper.
Result<Eigen::Vector3d> below_holder_target(const world::ClothWorld& world,
                                            const BelowHolderSequence& below,
                                            const world::SceneSettings& scene) {
  constexpr double kEdgeBand_m = 0.02, kExtremeBelow_m = 0.10;
  const Eigen::Vector3d below_point =
      world.gripper_pose(world::kLeftGripper).translation() - Eigen::Vector3d(0, 0, below.depth_m);
  const Eigen::Matrix3Xd x = world.positions_m();
  const Eigen::Vector3d towards_right(-scene.spread_axis.x(), -scene.spread_axis.y(), 0);
  Eigen::Index best = -1;
  double best_score = std::numeric_limits<double>::infinity();
  for (Eigen::Index v = 0; v < x.cols(); ++v) {
    double score = 0;
    if (below.aim == BelowHolderAim::under_holder) {
      score = (x.col(v) - below_point).norm();
    } else {
      const bool in_band = below.aim == BelowHolderAim::cloth_edge
                               ? std::abs(x(2, v) - below_point.z()) <= kEdgeBand_m
                               : x(2, v) <= below_point.z() + below.depth_m - kExtremeBelow_m;
      if (!in_band) continue;
      score = -(x.col(v) - below_point).dot(towards_right);
    }
    if (score < best_score) best_score = score, best = v;
  }
  if (best < 0) {
    return Error{below.aim == BelowHolderAim::cloth_edge
                     ? cat("no cloth within ", kEdgeBand_m * 100, " cm of ", below.depth_m,
                           " m below the holder")
                     : cat("no cloth ", kExtremeBelow_m, " m or more below the holder")};
  }
  return Eigen::Vector3d(x.col(best));
}

// The right gripper takes the cloth `below` the left one from the side, backing off and aiming
// again before the last approach as the lowest-point regrasp does, three attempts at most.
// Returns ObservedStep::below_holder_depth_m.
Result<double> grasp_below_holder(world::ClothWorld& world, const BelowHolderSequence& below,
                                  const world::SceneSettings& scene) {
  constexpr int kAttempts = 3;
  const Eigen::Vector3d back_off(0.12, 0, 0);
  for (int attempt = 0; attempt < kAttempts; ++attempt) {
    auto target = below_holder_target(world, below, scene);
    if (!target) return target.error();
    if (auto s =
            world::move_gripper(world, world::kRightGripper,
                                world::pose_sideways(*target - back_off), scene.move_speed_m_s);
        !s)
      return s.error();
    if (auto s = world::settle_scene(world, scene); !s) return s.error();
    target = below_holder_target(world, below, scene);
    if (!target) return target.error();
    if (auto s = world::move_gripper(world, world::kRightGripper, world::pose_sideways(*target),
                                     scene.approach_speed_m_s);
        !s)
      return s.error();
    if (!world.close_gripper(world::kRightGripper).vertices.empty()) {
      return below.aim == BelowHolderAim::under_holder
                 ? below.depth_m
                 : (*target - world.gripper_pose(world::kLeftGripper).translation()).norm();
    }
    world.open_gripper(world::kRightGripper);
    if (auto s = world::move_gripper(
            world, world::kRightGripper,
            world::pose_sideways(world.gripper_pose(world::kRightGripper).translation() - back_off),
            scene.approach_speed_m_s);
        !s)
      return s.error();
  }
  return Error{cat("the right gripper closed on nothing (", kAttempts, " attempts)")};
}

}  // namespace

Result<vision::StereoRig> head_cameras_looking_at(const robot::RobotModel& robot,
                                                  const vision::StereoRig& calibration,
                                                  const Eigen::Vector3d& target_m) {
  auto angles = robot.head_angles_to_look_at(target_m, robot::StereoEye::left);
  if (!angles) return angles.error();
  vision::StereoRig cameras = calibration;
  cameras.left.world_from_camera =
      robot.head_camera_pose(angles->pan_rad, angles->tilt_rad, robot::StereoEye::left);
  cameras.right.world_from_camera =
      robot.head_camera_pose(angles->pan_rad, angles->tilt_rad, robot::StereoEye::right);
  return cameras;
}

WorldSequenceSettings settings_at_daemon_hang(const daemon::HangConfig& hang,
                                              const robot::RobotModel& robot) {
  const Eigen::Isometry3d base =
      robot.with_base_at(hang.base_travel_m, 0.0).base_footprint_in_world();
  WorldSequenceSettings settings;
  const Eigen::Vector3d point = base * hang.point_m;
  settings.scene.hang_x_m = point.x();
  settings.scene.hang_y_m = point.y();
  settings.scene.hang_z_m = point.z();
  settings.view_target_m = base * hang.look_at_m;
  settings.spread_z_m = hang.view_z_m;
  settings.spread_view_target_m = base * hang.view_look_at_m;
  settings.view_separation = hang.view_sep;
  settings.base_travel_m = hang.base_travel_m;
  settings.scene.shake = {.cycles = hang.shake_cycles,
                          .amplitude_m = hang.shake_amplitude_m,
                          .frequency_hz = hang.shake_frequency_hz};
  return settings;
}

Result<WorldSequenceSettings> load_world_sequence_settings(const std::string& hang,
                                                           const std::string& daemon_config_path,
                                                           const std::string& robot_path) {
  if (hang == "beside-table") return WorldSequenceSettings{};
  if (hang != "unfurld") return Error{cat("--hang: '", hang, "' (known: unfurld, beside-table)")};
  auto config = daemon::load_daemon_config(daemon_config_path);
  if (!config) return config.error();
  auto robot = robot::load_robot_model(robot_path);
  if (!robot) return robot.error();
  return settings_at_daemon_hang(config->hang, *robot);
}

Result<SequenceCameras> sequence_cameras(const robot::RobotModel& robot,
                                         const vision::StereoRig& calibration,
                                         const WorldSequenceSettings& settings) {
  const robot::RobotModel placed = robot.with_base_at(settings.base_travel_m, 0.0);
  auto height = head_cameras_looking_at(placed, calibration, settings.view_target_m);
  if (!height) return Error{cat("head camera for the heights: ", height.error().message)};
  if (!settings.spread_view_target_m.allFinite())
    return SequenceCameras{height->left, height->left, height->right};
  auto view = head_cameras_looking_at(placed, calibration, settings.spread_view_target_m);
  if (!view) return Error{cat("head camera for the two-gripper view: ", view.error().message)};
  return SequenceCameras{height->left, view->left, height->right};
}

Result<SequenceCameras> load_sequence_cameras(const std::string& calibration_path,
                                              const std::string& robot_path,
                                              const WorldSequenceSettings& settings) {
  auto calibration = vision::load_camera_calibration(calibration_path);
  if (!calibration) return calibration.error();
  auto robot = robot::load_robot_model(robot_path);
  if (!robot) return robot.error();
  return sequence_cameras(*robot, calibration->stereo, settings);
}

Result<WorldSequence> run_world_sequence(
    const garment::GarmentSpec& spec, std::uint64_t seed, const SequenceCameras& cameras,
    const WorldSequenceSettings& settings,
    const std::function<Result<double>(const ObservedStep&)>& measure_height) {
  const auto started = std::chrono::steady_clock::now();
  auto garment = world::make_world_garment(spec, seed, settings.garment);
  if (!garment) return garment.error();
  const world::ClothParameters& parameters = settings.cloth;
  const world::TableBox table;
  const double radius_m =
      parameters.sphere_radius_per_edge * world::mean_edge_length_m(garment->mesh.mesh);
  auto cloth = world::ClothWorld::create(
      garment->mesh.mesh,
      world::layout_flat(garment->mesh, table, radius_m, table.centre_m.head<2>(),
                         1.6 + double(seed % 7)),
      parameters, table);
  if (!cloth) return cloth.error();
  world::ClothWorld& world = **cloth;
  for (int g : {world::kLeftGripper, world::kRightGripper}) {
    world.set_gripper_pose(g, world::park_pose(g));
  }
  if (auto crumpled = world::crumple(world, seed); !crumpled) {
    return Error{cat("crumple: ", crumpled.error().message)};
  }

  WorldSequence sequence;
  sequence.garment_id = spec.id;
  sequence.seed = seed;
  sequence.camera = cameras.height;
  sequence.right_camera = cameras.height_right;
  sequence.view_camera = cameras.view;
  uint64_t frame_seed = seed * 1000;
  const auto record = [&](StepKind kind, estimate::Gripper holding) {
    const vision::PinholeCamera& camera = is_two_gripper_view(kind) ? cameras.view : cameras.height;
    ObservedStep step;
    step.kind = kind;
    step.holding = holding;
    step.tool_poses = {world.gripper_pose(world::kLeftGripper),
                       world.gripper_pose(world::kRightGripper)};
    const Eigen::Matrix3Xd x = world.positions_m();
    const world::RenderScene scene = world::scene_of(world, x);
    step.frame = world::render_camera_frame(camera, scene, settings.noise, ++frame_seed);
    if (!is_two_gripper_view(kind)) {
      step.right_frame =
          world::render_camera_frame(cameras.height_right, scene, settings.noise, ++frame_seed);
    }
    sequence.steps.push_back(std::move(step));
    sequence.truth.push_back(world::ground_truth(world, *garment));
  };

  world::SceneSettings scene = settings.scene;
  // Spread across the line of sight, the left gripper on the image's left.
  Eigen::Vector2d sight(scene.hang_x_m - cameras.view.centre_m().x(),
                        scene.hang_y_m - cameras.view.centre_m().y());
  if (sight.norm() > 1e-6) scene.spread_axis = Eigen::Vector2d(-sight.y(), sight.x()).normalized();
  if (auto s = world::run_step(world, world::SceneStep::pick_up, scene); !s) {
    return Error{cat("pick-up: ", s.error().message)};
  }
  record(StepKind::pick_up, side_of(holder_of(world)));
  for (int k = 0; k < settings.lowest_point_regrasps; ++k) {
    if (auto s = world::run_step(world, world::SceneStep::grasp_lowest, scene); !s) {
      return Error{cat("lowest-point regrasp ", k + 1, ": ", s.error().message)};
    }
    record(StepKind::lowest_point_regrasp, side_of(holder_of(world)));
  }
  auto height = measure_height(sequence.steps.back());
  if (!height) return Error{cat("height before the spread: ", height.error().message)};
  scene.spread_sep_m = settings.view_separation.at_height_m(*height);
  sequence.separation_m = scene.spread_sep_m;
  const int holder = holder_of(world);
  const double hang_z_m = scene.hang_z_m;
  if (std::isfinite(settings.spread_z_m)) scene.hang_z_m = settings.spread_z_m;
  if (auto s = world::run_step(world, world::SceneStep::spread, scene); !s) {
    return Error{cat("spread: ", s.error().message)};
  }
  record(StepKind::second_grasp_and_spread, side_of(holder));
  if (settings.below_holder) {
    // As unfurld after its lowest-pair view: the left gripper keeps its end and hangs it, the
    // right one lets go and parks.
    world.open_gripper(world::kRightGripper);
    if (auto s = world::move_gripper(world, world::kRightGripper,
                                     world::park_pose(world::kRightGripper), 1.0);
        !s)
      return Error{cat("release: ", s.error().message)};
    world::SceneSettings hang = scene;
    hang.hang_z_m = hang_z_m;
    if (auto s = world::move_gripper(world, world::kLeftGripper, world::hang_pose(hang),
                                     hang.move_speed_m_s);
        !s)
      return Error{cat("release: ", s.error().message)};
    if (auto s = world::settle_scene(world, hang); !s)
      return Error{cat("release: ", s.error().message)};
    if (world.grasp(world::kLeftGripper).vertices.empty()) {
      return Error{"release: the left gripper dropped the garment"};
    }
    record(StepKind::release_and_hang, estimate::Gripper::left);
    auto depth_m = grasp_below_holder(world, *settings.below_holder, hang);
    if (!depth_m) return Error{cat("below-holder grasp: ", depth_m.error().message)};
    // unfurld spreads a below-holder pair no wider than 0.9 of the depth (the cloth between
    // them is at least that long).
    const double half_m = std::min(scene.spread_sep_m, 0.9 * *depth_m) / 2;
    if (auto s = world::spread_held(world, scene, half_m); !s) {
      return Error{cat("below-holder spread: ", s.error().message)};
    }
    record(StepKind::below_holder_grasp_and_spread, estimate::Gripper::left);
    sequence.steps.back().below_holder_depth_m = *depth_m;
  }
  sequence.garment = std::move(garment).value();
  sequence.world_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return sequence;
}

std::vector<Result<WorldSequence>> run_world_sequences(
    std::span<const garment::GarmentSpec> specs, int runs, std::uint64_t base_seed,
    const SequenceCameras& cameras, const WorldSequenceSettings& settings, int jobs,
    const std::function<void(int, int, const std::string&)>& progress) {
  std::vector<Result<WorldSequence>> sequences(size_t(std::max(runs, 0)), Error{"not run"});
  if (specs.empty()) return sequences;
  std::atomic<int> next{0};
  int done = 0;
  std::mutex report;
  const auto measure = [&](const ObservedStep& step) -> Result<double> {
    const int holder = step.holding == estimate::Gripper::left ? 0 : 1;
    const std::array<Eigen::Isometry3d, 1> other{step.tool_poses[1 - holder]};
    auto height = estimate::observe_height_reading(
        {cameras.height, step.frame, cameras.height_right, step.right_frame},
        step.tool_poses[holder], other);
    if (!height) return height.error();
    return height->height_m();
  };
  const auto worker = [&] {
    for (int run; (run = next++) < runs;) {
      const auto& spec = specs[size_t(run) % specs.size()];
      const std::uint64_t seed = base_seed * 100000 + std::uint64_t(run);
      auto sequence = run_world_sequence(spec, seed, cameras, settings, measure);
      const std::string line = cat(spec.id, " seed ", seed, ": ",
                                   sequence ? cat("ok, ", std::lround(sequence->world_wall_s), " s")
                                            : sequence.error().message);
      sequences[size_t(run)] = std::move(sequence);
      std::lock_guard lock(report);
      ++done;
      if (progress) progress(done, runs, line);
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::clamp(jobs, 1, 16); ++j) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  return sequences;
}

}  // namespace unfurl::eval
