#include "unfurl/world/scene_script.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "unfurl/core/strings.hpp"
#include "unfurl/world/motion.hpp"

namespace unfurl::world {
namespace {

constexpr double kSettleMax_s = 4.0;

int holding_gripper(const ClothWorld& world) {
  for (int g : {kLeftGripper, kRightGripper}) {
    if (!world.grasp(g).vertices.empty()) return g;
  }
  return -1;
}

// The free gripper takes the lowest point from the side (the paper's lowest-point regrasp). The
// cloth swings as the gripper comes near, so, as a robot re-reading its camera would, it takes
// the lowest point again before the last approach and, after a miss, backs off and tries again
// (at most kLowestPointAttempts times).
constexpr int kLowestPointAttempts = 3;

Result<int> grasp_lowest_with_free_gripper(ClothWorld& world, int holder,
                                           const SceneSettings& settings) {
  const int free = holder == kLeftGripper ? kRightGripper : kLeftGripper;
  const auto lowest_point = [&] {
    const Eigen::Matrix3Xd x = world.positions_m();
    Eigen::Index lowest = 0;
    x.row(2).minCoeff(&lowest);
    return Eigen::Vector3d(x.col(lowest));
  };
  const Eigen::Vector3d back_off(0.12, 0, 0);
  for (int attempt = 0; attempt < kLowestPointAttempts; ++attempt) {
    if (auto s = move_gripper(world, free, pose_sideways(lowest_point() - back_off),
                              settings.move_speed_m_s);
        !s) {
      return s.error();
    }
    if (auto s = settle_scene(world, settings); !s) return s.error();
    if (auto s =
            move_gripper(world, free, pose_sideways(lowest_point()), settings.approach_speed_m_s);
        !s)
      return s.error();
    if (!world.close_gripper(free).vertices.empty()) return free;
    world.open_gripper(free);
    if (auto s = move_gripper(world, free,
                              pose_sideways(world.gripper_pose(free).translation() - back_off),
                              settings.approach_speed_m_s);
        !s)
      return s.error();
  }
  return Error{cat("scene: the ", free == kLeftGripper ? "left" : "right",
                   " gripper closed on nothing at the lowest point (", kLowestPointAttempts,
                   " attempts)")};
}

}  // namespace

Eigen::Isometry3d hang_pose(const SceneSettings& settings, double offset_m) {
  const Eigen::Vector2d at =
      Eigen::Vector2d(settings.hang_x_m, settings.hang_y_m) + offset_m * settings.spread_axis;
  return pose_from_above({at.x(), at.y(), settings.hang_z_m});
}

Status settle_scene(ClothWorld& world, const SceneSettings& settings) {
  auto settled = world.settle(kSettleMax_s, settings.settle_window_s, settings.settle_tolerance_m);
  if (!settled) return settled.error();
  return {};
}

Status shake_held(ClothWorld& world, int gripper, const ShakeSettings& shake) {
  if (shake.cycles <= 0) return {};
  if (!(shake.amplitude_m > 0) || !(shake.frequency_hz > 0)) {
    return Error{cat("shake: amplitude ", shake.amplitude_m, " m, frequency ", shake.frequency_hz,
                     " Hz (both must be positive)")};
  }
  constexpr double kStep_s = 0.01;
  const Eigen::Isometry3d start = world.gripper_pose(gripper);
  const int steps = int(std::lround(shake.cycles / shake.frequency_hz / kStep_s));
  for (int k = 1; k <= steps; ++k) {
    Eigen::Isometry3d pose = start;
    pose.translation().z() +=
        shake.amplitude_m * std::sin(2 * std::numbers::pi * shake.frequency_hz * k * kStep_s);
    world.set_gripper_pose(gripper, k == steps ? start : pose);
    if (auto s = world.advance(kStep_s); !s) return s;
  }
  return {};
}

Status spread_held(ClothWorld& world, const SceneSettings& settings, double half_m) {
  // Two grippers on one garment move together, first level and close, then apart.
  if (auto s = move_grippers(world, hang_pose(settings, half_m * 0.3),
                             hang_pose(settings, -half_m * 0.3), settings.move_speed_m_s);
      !s) {
    return s;
  }
  if (auto s = move_grippers(world, hang_pose(settings, half_m), hang_pose(settings, -half_m),
                             settings.approach_speed_m_s);
      !s) {
    return s;
  }
  return settle_scene(world, settings);
}

std::string_view to_string(SceneStep step) {
  switch (step) {
    case SceneStep::pick_up:
      return "pick-up";
    case SceneStep::grasp_lowest:
      return "grasp-lowest";
    case SceneStep::spread:
      return "spread";
    case SceneStep::lay_down:
      return "lay-down";
  }
  return "?";
}

Result<std::vector<SceneStep>> parse_script(std::string_view text) {
  std::vector<SceneStep> steps;
  int position = 0;
  for (const auto& raw : split(text, ',')) {
    ++position;
    const std::string token(trim(raw));
    bool known = false;
    for (SceneStep step :
         {SceneStep::pick_up, SceneStep::grasp_lowest, SceneStep::spread, SceneStep::lay_down}) {
      if (token == to_string(step)) {
        steps.push_back(step);
        known = true;
      }
    }
    if (!known) {
      return Error{cat("script step ", position, ": unknown step '", token,
                       "' (known: pick-up, grasp-lowest, spread, lay-down)")};
    }
  }
  if (steps.empty()) return Error{"script: no steps"};
  return steps;
}

Status run_step(ClothWorld& world, SceneStep step, const SceneSettings& settings) {
  const int holder = holding_gripper(world);
  if (step != SceneStep::pick_up && holder < 0) {
    return Error{cat("scene: ", to_string(step), " needs a held garment; nothing is held")};
  }
  switch (step) {
    case SceneStep::pick_up: {
      if (holder >= 0) return Error{"scene: pick-up needs both grippers empty"};
      // The heap's highest point, grasped from above down to the table (a grasp there may close
      // on several layers, as a real one does). The fingers go 3 cm into the heap (not below the
      // table): a heap taller than the fingers are long is grasped near its top, as a real
      // gripper stopped by the cloth would. A miss (the approach pushed a fold aside) is tried
      // again deeper, at the heap's highest point as it lies then.
      constexpr int kAttempts = 4;
      Eigen::Vector3d point = Eigen::Vector3d::Zero();
      bool caught = false;
      for (int attempt = 0; attempt < kAttempts && !caught; ++attempt) {
        const Eigen::Matrix3Xd x = world.positions_m();
        Eigen::Index highest = 0;
        x.row(2).maxCoeff(&highest);
        point = x.col(highest);
        point.z() = std::max(world.table().top_z_m() + 0.005, point.z() - 0.03 - 0.015 * attempt);
        if (auto s = move_gripper(world, kLeftGripper,
                                  pose_from_above(point + Eigen::Vector3d(0, 0, 0.15)), 1.5);
            !s) {
          return s;
        }
        if (auto s = move_gripper(world, kLeftGripper, pose_from_above(point),
                                  settings.approach_speed_m_s);
            !s)
          return s;
        caught = !world.close_gripper(kLeftGripper).vertices.empty();
        if (!caught) world.open_gripper(kLeftGripper);
      }
      if (!caught) {
        return Error{cat("scene: pick-up closed on nothing (", kAttempts, " attempts)")};
      }
      if (auto s = move_gripper(world, kLeftGripper,
                                pose_from_above({point.x(), point.y(), settings.hang_z_m}),
                                settings.move_speed_m_s);
          !s) {
        return s;
      }
      if (auto s = move_gripper(world, kLeftGripper, hang_pose(settings), settings.move_speed_m_s);
          !s)
        return s;
      if (auto s = shake_held(world, kLeftGripper, settings.shake); !s) return s;
      return settle_scene(world, settings);
    }
    case SceneStep::grasp_lowest: {
      auto free = grasp_lowest_with_free_gripper(world, holder, settings);
      if (!free) return free.error();
      world.open_gripper(holder);
      if (auto s = move_gripper(world, holder, park_pose(holder), 1.0); !s) return s;
      if (auto s = move_gripper(world, *free, hang_pose(settings), settings.move_speed_m_s); !s)
        return s;
      if (auto s = shake_held(world, *free, settings.shake); !s) return s;
      return settle_scene(world, settings);
    }
    case SceneStep::spread: {
      auto free = grasp_lowest_with_free_gripper(world, holder, settings);
      if (!free) return free.error();
      return spread_held(world, settings, settings.spread_sep_m / 2);
    }
    case SceneStep::lay_down: {
      // Lower onto the table while moving away from the robot, so the garment is dragged flat
      // (the drag-preserving lay-down of §VI). Grippers that hold nothing stay where they are.
      const TableBox& table = world.table();
      const double front_x = table.centre_m.x() - table.half_size_m.x();
      auto lay_pose = [&](int g, double x_m, double z_m) {
        if (world.grasp(g).vertices.empty()) return world.gripper_pose(g);
        return pose_from_above({x_m, world.gripper_pose(g).translation().y(), z_m});
      };
      if (auto s = move_grippers(world, lay_pose(kLeftGripper, front_x + 0.05, 0.95),
                                 lay_pose(kRightGripper, front_x + 0.05, 0.95));
          !s) {
        return s;
      }
      const double low_z = table.top_z_m() + 0.03;
      if (auto s = move_grippers(world, lay_pose(kLeftGripper, front_x + 0.4, low_z),
                                 lay_pose(kRightGripper, front_x + 0.4, low_z), 0.3);
          !s) {
        return s;
      }
      world.open_gripper(kLeftGripper);
      world.open_gripper(kRightGripper);
      if (auto s = move_grippers(world, park_pose(kLeftGripper), park_pose(kRightGripper), 1.0);
          !s) {
        return s;
      }
      return settle_scene(world, settings);
    }
  }
  return {};
}

}  // namespace unfurl::world
