// Scripted gripper motion for the world's own sequences (crumpling, `unfurl-world scene`). In the
// served world the grippers follow the emulated drives instead.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "unfurl/core/result.hpp"
#include "unfurl/world/cloth_world.hpp"

namespace unfurl::world {

// Moves the gripper in a straight line (orientation slerped) at `speed_m_s`, stepping the physics
// every 10 ms as it goes.
Status move_gripper(ClothWorld& world, int gripper, const Eigen::Isometry3d& target,
                    double speed_m_s = 0.4);

// Moves both grippers at once, each in a straight line, arriving together (the slower sets the
// pace). Two grippers holding one garment must move together, or the cloth between them is
// stretched until it slips out of one.
Status move_grippers(ClothWorld& world, const Eigen::Isometry3d& left_target,
                     const Eigen::Isometry3d& right_target, double speed_m_s = 0.4);

// A gripper pose whose approach axis (tool z) points straight down, jaws closing along `yaw_rad`.
Eigen::Isometry3d pose_from_above(const Eigen::Vector3d& point_m, double yaw_rad = 0.0);
// A pose approaching horizontally along +x (from the robot), for grasps in the air.
Eigen::Isometry3d pose_sideways(const Eigen::Vector3d& point_m);

// Crumples the cloth lying on the table, deterministically from `seed`: picks it up by a random
// vertex, lifts it, lowers it onto the table while swirling and lets go (a garment dropped in a
// heap, as the paper's runs start). Around the table's centre (the default) the heap lands within
// ±0.1 m (x) / ±0.15 m (y) plus a swirl of up to 0.15 m; around a given `heap_centre_m`, within
// ±0.03 / ±0.05 m plus up to 0.1 m, where the arms reach it. Both grippers end open and parked.
// A heap with less than 98% of the cloth on the table (fraction_on_table; draped over its edge)
// is crumpled again from where it lies, up to six times in all, else an Error; cloth wholly off
// the table (on the floor) is picked up by its highest vertex.
Status crumple(ClothWorld& world, std::uint64_t seed,
               std::optional<Eigen::Vector2d> heap_centre_m = std::nullopt);

// Gripper park poses, out of the camera's way.
Eigen::Isometry3d park_pose(int gripper);

// The fraction of the cloth's vertices over the table's top (within its extent, not below it).
double fraction_on_table(const ClothWorld& world);

}  // namespace unfurl::world
