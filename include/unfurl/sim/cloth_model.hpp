// The strain-limited cloth of the paper's §V, prepared once per mesh for every solve on it.
//
// For triangle e with rest edge matrix Dm_e (2×2, in the triangle's own plane) the deformation
// gradient is F_e(X) = [x_b − x_a, x_c − x_a] Dm_e⁻¹ = Σ_v x_v g_{e,v}ᵀ, linear in the positions;
// `shape_gradients[e]` holds the three rows g_{e,a}, g_{e,b}, g_{e,c}. A configuration is
// admissible when σ_max(F_e) ≤ sigma for every triangle (σ = 1.03 in the paper).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/garment/mesh.hpp"

namespace unfurl::sim {

// One grasped vertex held at a fixed point (the gripper).
struct GraspPoint {
  int vertex = -1;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

class ClothModel {
 public:
  // `source` names the mesh in error messages (a file name or an article id).
  static Result<ClothModel> create(const garment::Mesh& mesh, double sigma = 1.03,
                                   const std::string& source = "mesh");

  int vertex_count() const { return vertex_count_; }
  int triangle_count() const { return static_cast<int>(triangles_.size()); }
  double sigma() const { return sigma_; }
  const std::vector<std::array<int, 3>>& triangles() const { return triangles_; }
  // Rows are g_a, g_b, g_c: F_e = Σ_k x_{t[k]} row(k).
  const std::vector<Eigen::Matrix<double, 3, 2>>& shape_gradients() const {
    return shape_gradients_;
  }
  const Eigen::Matrix3Xd& rest_m() const { return rest_m_; }
  // Connected components (by shared vertices); a component without a grasp falls forever.
  const std::vector<int>& component_of_vertex() const { return component_; }
  int component_count() const { return component_count_; }

  Eigen::Matrix<double, 3, 2> deformation_gradient(const Eigen::Matrix3Xd& positions,
                                                   int triangle) const;
  // max over triangles of σ_max(F_e).
  double max_strain(const Eigen::Matrix3Xd& positions) const;

  // Bad grasps are input errors (not solver outcomes): id out of range, a vertex grasped twice
  // at different points, a connected piece of cloth that no gripper holds.
  Status check_grasps(const std::vector<GraspPoint>& grasps) const;

 private:
  int vertex_count_ = 0;
  double sigma_ = 1.03;
  std::vector<std::array<int, 3>> triangles_;
  std::vector<Eigen::Matrix<double, 3, 2>> shape_gradients_;
  Eigen::Matrix3Xd rest_m_;
  std::vector<int> component_;
  int component_count_ = 0;
};

}  // namespace unfurl::sim
