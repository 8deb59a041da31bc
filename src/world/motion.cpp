#include "unfurl/world/motion.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "unfurl/core/strings.hpp"

namespace unfurl::world {

namespace {

constexpr double kStep_s = 0.01;
// A crumple whose heap keeps less of the cloth on the table than this is made again.
constexpr double kHeapOnTableFraction = 0.98;
// How high over the table top a crumple lifts cloth picked up from the floor, at most (longer
// than any garment hangs).
constexpr double kMaxCrumpleLift_m = 2.0;
// Crumples made at most (the towel at seed 4 in the sanitizer build kept 97% on after four).
constexpr int kMaxCrumples = 6;

// Within the table's x/y extent, at any height.
bool over_table_footprint(const TableBox& table, const Eigen::Vector3d& point_m) {
  const Eigen::Vector3d offset = point_m - table.centre_m;
  return std::abs(offset.x()) <= table.half_size_m.x() &&
         std::abs(offset.y()) <= table.half_size_m.y();
}

// Over the table top (within its x/y extent, at most 1 cm below its surface).
bool on_table_top(const TableBox& table, const Eigen::Vector3d& point_m) {
  return over_table_footprint(table, point_m) && point_m.z() >= table.top_z_m() - 0.01;
}

// Straight-line path between two poses, orientation slerped.
struct Path {
  Eigen::Isometry3d start, target;
  // Turning counts as distance too (0.1 m per radian), so pure rotations take time.
  double length_m() const {
    const Eigen::Quaterniond q0(start.rotation()), q1(target.rotation());
    return (target.translation() - start.translation()).norm() + 0.1 * q0.angularDistance(q1);
  }
  Eigen::Isometry3d at(double s) const {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::Quaterniond(start.rotation())
                        .slerp(s, Eigen::Quaterniond(target.rotation()))
                        .toRotationMatrix();
    pose.translation() = (1 - s) * start.translation() + s * target.translation();
    return pose;
  }
};

int step_count(double length_m, double speed_m_s) {
  return std::max(1, static_cast<int>(std::ceil(length_m / (speed_m_s * kStep_s))));
}

}  // namespace

Status move_gripper(ClothWorld& world, int gripper, const Eigen::Isometry3d& target,
                    double speed_m_s) {
  const Path path{world.gripper_pose(gripper), target};
  const int steps = step_count(path.length_m(), speed_m_s);
  for (int k = 1; k <= steps; ++k) {
    world.set_gripper_pose(gripper, path.at(static_cast<double>(k) / steps));
    if (auto status = world.advance(kStep_s); !status) return status;
  }
  return {};
}

Status move_grippers(ClothWorld& world, const Eigen::Isometry3d& left_target,
                     const Eigen::Isometry3d& right_target, double speed_m_s) {
  const Path left{world.gripper_pose(kLeftGripper), left_target};
  const Path right{world.gripper_pose(kRightGripper), right_target};
  const int steps = step_count(std::max(left.length_m(), right.length_m()), speed_m_s);
  for (int k = 1; k <= steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    world.set_gripper_pose(kLeftGripper, left.at(s));
    world.set_gripper_pose(kRightGripper, right.at(s));
    if (auto status = world.advance(kStep_s); !status) return status;
  }
  return {};
}

Eigen::Isometry3d pose_from_above(const Eigen::Vector3d& point_m, double yaw_rad) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  pose.translation() = point_m;
  return pose;
}

Eigen::Isometry3d pose_sideways(const Eigen::Vector3d& point_m) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // Tool z along +x (away from the robot); the jaws (tool x) close vertically.
  pose.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pose.translation() = point_m;
  return pose;
}

Eigen::Isometry3d park_pose(int gripper) {
  Eigen::Isometry3d pose = pose_from_above({0.35, gripper == kLeftGripper ? 0.45 : -0.45, 1.45});
  return pose;
}

namespace {

// The vertex a crumple picks the cloth up by: a random one over the table top, else (the heap
// slid off and lies on the floor or hangs over an edge) the highest beside the table, which is
// on top of the cloth there. Not one under the table top: the world's default table is a slab
// (the tests', the evaluation's), and a gripper lifting cloth from under it pulls the cloth up
// against its underside (the jeans at seed 100010, four crumples from the floor).
std::optional<int> vertex_to_pick(const ClothWorld& world, std::mt19937_64& rng) {
  const Eigen::Matrix3Xd x = world.positions_m();
  const TableBox& table = world.table();
  std::vector<int> on_top;
  std::optional<int> highest_beside, highest;
  for (int v = 0; v < x.cols(); ++v) {
    if (on_table_top(table, x.col(v))) on_top.push_back(v);
    if (!highest || x(2, v) > x(2, *highest)) highest = v;
    if (!over_table_footprint(table, x.col(v)) &&
        (!highest_beside || x(2, v) > x(2, *highest_beside)))
      highest_beside = v;
  }
  if (on_top.empty()) return highest_beside ? highest_beside : highest;
  return on_top[size_t(std::uniform_int_distribution<int>(0, int(on_top.size()) - 1)(rng))];
}

// Before a crumple lets go: cloth hanging over an edge of the table (a long garment swirled down
// near it) is drawn back across the top by the gripper still holding the heap, so that its
// weight does not pull the rest off after the release (the hand towel at seed 100001 slid off
// the far edge, was crumpled again from the floor, and slid off the near one). Per axis the heap
// moves away from the edge it hangs over by what hangs there (how far beyond the edge plus how
// far down), at most to 0.1 m inside the opposite edge; cloth over both opposite edges is left.
Status draw_heap_onto_table(ClothWorld& world, int hand) {
  const TableBox& table = world.table();
  for (int pass = 0; pass < 3; ++pass) {
    if (fraction_on_table(world) >= kHeapOnTableFraction) return {};
    const Eigen::Matrix3Xd x = world.positions_m();
    // hanging[axis][side]: the most cloth hanging over that edge (side 0: the − edge).
    double hanging[2][2] = {{0, 0}, {0, 0}};
    for (int v = 0; v < x.cols(); ++v) {
      if (on_table_top(table, x.col(v))) continue;
      const double below_m = std::max(0.0, table.top_z_m() - x(2, v));
      for (int axis = 0; axis < 2; ++axis) {
        const double offset = x(axis, v) - table.centre_m[axis];
        const double beyond = std::abs(offset) - table.half_size_m[axis];
        if (beyond > -0.02) {
          double& most = hanging[axis][offset > 0 ? 1 : 0];
          most = std::max(most, std::max(beyond, 0.0) + below_m);
        }
      }
    }
    Eigen::Vector3d target = world.gripper_pose(hand).translation();
    for (int axis = 0; axis < 2; ++axis) {
      const double toward_plus = hanging[axis][0], toward_minus = hanging[axis][1];
      if ((toward_plus > 0) == (toward_minus > 0)) continue;  // neither edge, or both
      const double limit = table.half_size_m[axis] - 0.1;
      const double shift = toward_plus > 0 ? toward_plus + 0.03 : -(toward_minus + 0.03);
      target[axis] = table.centre_m[axis] +
                     std::clamp(target[axis] - table.centre_m[axis] + shift, -limit, limit);
    }
    if ((target - world.gripper_pose(hand).translation()).norm() < 0.01) return {};
    if (auto s = move_gripper(world, hand, pose_from_above(target), 0.2); !s) return s;
  }
  return {};
}

// One crumple from wherever the cloth lies: a vertex lifted, swirled down over the heap centre,
// let go, settled.
Status crumple_once(ClothWorld& world, std::uint64_t seed, std::mt19937_64& rng,
                    std::optional<Eigen::Vector2d> heap_centre_m) {
  const TableBox& table = world.table();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int hand = kLeftGripper;
  world.open_gripper(kLeftGripper);
  world.open_gripper(kRightGripper);
  // A closing on a single flat layer can miss (the t-shirt at seed 3 lay uncrumpled): another
  // vertex, up to five times, so every seed starts from a heap. Each miss can push the cloth, and
  // a heap part-way over an edge slides on while the gripper moves (the jeans at seeds 100010 and
  // 100017 slid off the table whole between two attempts): the positions are read afresh for
  // each attempt.
  for (int attempt = 0; attempt < 5 && world.grasp(hand).vertices.empty(); ++attempt) {
    const std::optional<int> vertex = vertex_to_pick(world, rng);
    if (!vertex) return Error{cat("crumple (seed ", seed, "): the cloth has no vertices")};
    const Eigen::Vector3d p = world.positions_m().col(*vertex);
    if (auto s = move_gripper(world, hand, pose_from_above(p + Eigen::Vector3d(0, 0, 0.15)), 2.0);
        !s) {
      return s;
    }
    if (auto s = move_gripper(world, hand, pose_from_above(p + Eigen::Vector3d(0, 0, 0.004))); !s) {
      return s;
    }
    world.close_gripper(hand);
    if (world.grasp(hand).vertices.empty()) world.open_gripper(hand);
  }
  if (world.grasp(hand).vertices.empty()) {
    return Error{cat("crumple (seed ", seed, "): the gripper closed on nothing five times")};
  }
  const double lift_m = 0.25 + 0.25 * unit(rng);
  const Eigen::Vector2d around = heap_centre_m.value_or(table.centre_m.head<2>());
  // Around a given centre the heap stays within ~0.13 m of it in x (the arms' reach from above
  // on the table is ~0.35 m deep); around the table's centre it may land anywhere near it.
  const double jitter_x_m = heap_centre_m ? 0.03 : 0.1, jitter_y_m = heap_centre_m ? 0.05 : 0.15;
  const Eigen::Vector3d centre(around.x() - jitter_x_m + 2 * jitter_x_m * unit(rng),
                               around.y() - jitter_y_m + 2 * jitter_y_m * unit(rng),
                               table.top_z_m());
  // Picked below the table top (off it), up first until the cloth hangs clear of the top, then
  // across: drawn over the edge instead, a pair of jeans wrapped over it, hung down the table's
  // side and pulled the rest off again when let go (seed 100010, all six crumples).
  if (Eigen::Vector3d up = world.gripper_pose(hand).translation(); up.z() < table.top_z_m()) {
    up.z() = std::max(up.z(), table.top_z_m() + lift_m + 0.3) - 0.1;
    do {
      up.z() += 0.1;
      if (auto s = move_gripper(world, hand, pose_from_above(up), 0.8); !s) return s;
    } while (world.positions_m().row(2).minCoeff() < table.top_z_m() + 0.05 &&
             up.z() < table.top_z_m() + kMaxCrumpleLift_m);
    if (auto s = move_gripper(world, hand, pose_from_above({centre.x(), centre.y(), up.z()}), 0.8);
        !s) {
      return s;
    }
  }
  if (auto s = move_gripper(world, hand,
                            pose_from_above(centre + Eigen::Vector3d(0, 0, lift_m + 0.3)), 0.8);
      !s) {
    return s;
  }
  // Swirl down: a circle of random radius and direction while lowering to just above the table.
  const double radius_m = 0.05 + (heap_centre_m ? 0.05 : 0.1) * unit(rng);
  const double phase = 2 * M_PI * unit(rng);
  const double direction = unit(rng) < 0.5 ? -1.0 : 1.0;
  constexpr int kSegments = 24;
  for (int k = 1; k <= kSegments; ++k) {
    const double s = static_cast<double>(k) / kSegments;
    const double angle = phase + direction * 2 * M_PI * s;
    const Eigen::Vector3d point =
        centre + Eigen::Vector3d(radius_m * std::cos(angle), radius_m * std::sin(angle),
                                 (1 - s) * (lift_m + 0.3) + 0.03);
    if (auto st = move_gripper(world, hand, pose_from_above(point), 0.5); !st) return st;
  }
  if (auto s = draw_heap_onto_table(world, hand); !s) return s;
  world.open_gripper(hand);
  if (auto s = move_gripper(world, hand, park_pose(hand), 2.0); !s) return s;
  if (auto settled = world.settle(3.0); !settled) return settled.error();
  return {};
}

}  // namespace

double fraction_on_table(const ClothWorld& world) {
  const TableBox& table = world.table();
  const Eigen::Matrix3Xd x = world.positions_m();
  int on = 0;
  for (int v = 0; v < x.cols(); ++v) on += on_table_top(table, x.col(v)) ? 1 : 0;
  return x.cols() ? static_cast<double>(on) / x.cols() : 0.0;
}

Status crumple(ClothWorld& world, std::uint64_t seed,
               std::optional<Eigen::Vector2d> heap_centre_m) {
  std::mt19937_64 rng(seed);
  // A swirl near the table's front edge can drape the garment over it (the t-shirt at seed 1
  // fell off towards the robot, out of the head camera's view of the table): crumpled again from
  // where it lies, up to kMaxCrumples times, so that every seed starts from a heap on the table.
  for (int attempt = 0;; ++attempt) {
    if (auto s = crumple_once(world, seed, rng, heap_centre_m); !s) return s;
    const double on_table = fraction_on_table(world);
    if (on_table >= kHeapOnTableFraction) return {};
    if (attempt + 1 == kMaxCrumples) {
      return Error{cat("crumple (seed ", seed, "): only ", on_table,
                       " of the cloth lies on the table after ", kMaxCrumples, " crumples")};
    }
  }
}

}  // namespace unfurl::world
