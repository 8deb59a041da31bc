// Graspability of a vertex in a configuration, the paper's Algorithm 2 (§VI): vertex s is
// graspable in configuration X when no vertex i with geodesic distance D(i, s) > d₁ lies within
// Euclidean distance d₂ of x_s (strict inequalities, as printed). A gripper closing on s would
// otherwise also take cloth that is far from s on the surface (a sleeve folded onto the chest).
//
// On the two-sided garment meshes (garment_mesh.hpp) the front and back sheets of a flat region
// lie on top of each other, and a front vertex's back copy is 2× its distance to the outline away
// on the surface: interior vertices deeper than d₁/2 inside a flat region are not graspable,
// which is the physics (a grasp from above there takes both layers). Outline vertices, where
// the paper's desired grasps are, are not affected.
//
// Cost: the vertices are sorted along the configuration's longest axis and each vertex checks
// only those less than d₂ from it along that axis: O(N log N + N·w), w the vertices in a slab of
// width 2·d₂, instead of Algorithm 2's N² pairs. `graspable_reference` is Algorithm 2 literally,
// for the tests. Measured in bench/plan_bench.cpp.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace unfurl::plan {

// d₁ and d₂ of Algorithm 2 (firmware-config/planner.yaml, section graspable).
struct GraspabilityThresholds {
  double geodesic_m = 0.15;   // d₁: farther than this on the surface is "not local"
  double euclidean_m = 0.04;  // d₂: closer than this in space is "would be grasped too"
};

// Algorithm 2 for one vertex, literally (O(N)). `geodesic_m` is N×N (garment::geodesic_distances),
// `positions_m` 3×N. Sizes that do not match are a programmer error (asserted).
bool graspable_reference(const Eigen::MatrixXd& geodesic_m, const Eigen::Matrix3Xd& positions_m,
                         int vertex, const GraspabilityThresholds& thresholds);

// Algorithm 2 for every vertex at once: flags[s] = 1 when s is graspable. Identical answers to
// graspable_reference. Reuses its buffers between calls; not shareable between threads.
class GraspabilityChecker {
 public:
  GraspabilityChecker(const Eigen::MatrixXd& geodesic_m, GraspabilityThresholds thresholds);

  const GraspabilityThresholds& thresholds() const { return thresholds_; }
  int vertex_count() const { return static_cast<int>(geodesic_m_.cols()); }

  // positions_m: 3×N. The result is valid until the next call.
  const std::vector<uint8_t>& graspable(const Eigen::Matrix3Xd& positions_m);

 private:
  const Eigen::MatrixXd& geodesic_m_;
  GraspabilityThresholds thresholds_;
  std::vector<int> order_;  // vertex ids sorted along the longest axis
  std::vector<double> sorted_;
  std::vector<uint8_t> flags_;
};

// Convenience: the graspable vertex ids, ascending.
std::vector<int> graspable_vertices(const Eigen::MatrixXd& geodesic_m,
                                    const Eigen::Matrix3Xd& positions_m,
                                    const GraspabilityThresholds& thresholds);

}  // namespace unfurl::plan
