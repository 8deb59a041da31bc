// Scripted sequences for `unfurl-world scene`: the paper's manipulation primitives (§III: pick
// up, regrasp the lowest point, spread between two grippers, lay down) moved in Cartesian space,
// so a person can look at what the world does without the daemon or the drives.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/world/cloth_world.hpp"

namespace unfurl::world {

enum class SceneStep { pick_up, grasp_lowest, spread, lay_down };

std::string_view to_string(SceneStep step);
// "pick-up,grasp-lowest,spread,lay-down": the error names the bad token and its position.
Result<std::vector<SceneStep>> parse_script(std::string_view text);

// Beyond the paper: the holding gripper shakes a one-gripper hang up and down before it settles,
// so that cloth bunched by friction can fall open (the world's crumpled garments often hang short
// and bunched where the simulation hangs them straight: README "The folded hang").
struct ShakeSettings {
  int cycles = 0;  // none: the paper's hang
  double amplitude_m = 0.05;
  double frequency_hz = 2.0;
};

struct SceneSettings {
  double hang_x_m = 0.45;  // where a held garment hangs: in front of the table's edge
  double hang_y_m = 0.0;
  double hang_z_m = 1.5;      // gripper height while hanging
  double spread_sep_m = 0.4;  // gripper separation of the two-point view
  // Horizontal unit direction from the right gripper to the left one in the two-point view (the
  // robot's +y by default; across the camera's line of sight when the head looks sideways).
  Eigen::Vector2d spread_axis{0.0, 1.0};
  double move_speed_m_s = 0.8;      // carrying moves (the approaches are slower)
  double approach_speed_m_s = 0.4;  // the last few centimetres to a grasp
  // Settled: no vertex moved more than this over the window (what a camera needs, not rest).
  double settle_window_s = 0.3;
  double settle_tolerance_m = 0.005;
  // After the pick-up's hang and each lowest-point regrasp's hang.
  ShakeSettings shake = {};
};

// The pose a held garment hangs from: above (hang_x_m, hang_y_m, hang_z_m), `offset_m` along the
// spread axis (towards the left gripper's side).
Eigen::Isometry3d hang_pose(const SceneSettings& settings, double offset_m = 0.0);
// Lets the cloth settle as far as a camera needs (settle_window_s, settle_tolerance_m).
Status settle_scene(ClothWorld& world, const SceneSettings& settings);
// The gripper moves up and down about where it is, z(t) = z₀ + A·sin(2πft), for `shake.cycles`
// cycles, stepping the physics every 10 ms, and ends where it started; nothing without cycles.
Status shake_held(ClothWorld& world, int gripper, const ShakeSettings& shake);
// Both grippers hold the garment: they spread to half_m either side of the hang point, moving
// together, and the cloth settles.
Status spread_held(ClothWorld& world, const SceneSettings& settings, double half_m);

// Runs one step and lets the cloth settle. Which gripper holds is read from the world: a step
// that needs a held garment (grasp-lowest, spread, lay-down) fails without one.
Status run_step(ClothWorld& world, SceneStep step, const SceneSettings& settings = {});

}  // namespace unfurl::world
