#include "unfurl/sim/cloth_model.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <numeric>

#include "unfurl/core/strings.hpp"

namespace unfurl::sim {
namespace {

int find_root(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

}  // namespace

Result<ClothModel> ClothModel::create(const garment::Mesh& mesh, double sigma,
                                      const std::string& source) {
  if (!(sigma >= 1.0) || !std::isfinite(sigma)) {
    return Error{
        cat(source, ": sigma must be a finite number >= 1 (1 = inextensible), got ", sigma)};
  }
  if (auto status = garment::validate(mesh, source); !status) return status.error();
  ClothModel model;
  model.vertex_count_ = mesh.vertex_count();
  model.sigma_ = sigma;
  model.triangles_ = mesh.triangles;
  model.rest_m_ = mesh.rest_m;
  model.shape_gradients_.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    // Dm in the triangle's own orthonormal frame (u along the first edge).
    const Eigen::Vector3d e1 = mesh.rest_m.col(t[1]) - mesh.rest_m.col(t[0]);
    const Eigen::Vector3d e2 = mesh.rest_m.col(t[2]) - mesh.rest_m.col(t[0]);
    const Eigen::Vector3d u = e1.normalized();
    const Eigen::Vector3d w = (e1.cross(e2)).cross(e1).normalized();
    Eigen::Matrix2d dm;
    dm << e1.dot(u), e2.dot(u), 0.0, e2.dot(w);
    Eigen::Matrix<double, 3, 2> k;
    k << -1, -1, 1, 0, 0, 1;
    model.shape_gradients_.push_back(k * dm.inverse());
  }
  std::vector<int> parent(model.vertex_count_);
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& t : mesh.triangles) {
    for (int k = 1; k < 3; ++k) parent[find_root(parent, t[k])] = find_root(parent, t[0]);
  }
  model.component_.assign(model.vertex_count_, -1);
  std::vector<int> id_of_root(model.vertex_count_, -1);
  for (int v = 0; v < model.vertex_count_; ++v) {
    const int root = find_root(parent, v);
    if (id_of_root[root] < 0) id_of_root[root] = model.component_count_++;
    model.component_[v] = id_of_root[root];
  }
  return model;
}

Eigen::Matrix<double, 3, 2> ClothModel::deformation_gradient(const Eigen::Matrix3Xd& positions,
                                                             int triangle) const {
  const auto& t = triangles_[triangle];
  const auto& g = shape_gradients_[triangle];
  return positions.col(t[0]) * g.row(0) + positions.col(t[1]) * g.row(1) +
         positions.col(t[2]) * g.row(2);
}

double ClothModel::max_strain(const Eigen::Matrix3Xd& positions) const {
  double worst = 0;
  for (int e = 0; e < triangle_count(); ++e) {
    const Eigen::Matrix<double, 3, 2> f = deformation_gradient(positions, e);
    const Eigen::Matrix2d c = f.transpose() * f;
    // Largest eigenvalue of the 2×2 Gram matrix, in closed form.
    const double half_trace = 0.5 * (c(0, 0) + c(1, 1));
    const double half_difference = 0.5 * (c(0, 0) - c(1, 1));
    const double radius = std::sqrt(half_difference * half_difference + c(0, 1) * c(0, 1));
    worst = std::max(worst, std::sqrt(half_trace + radius));
  }
  return worst;
}

Status ClothModel::check_grasps(const std::vector<GraspPoint>& grasps) const {
  if (grasps.empty()) return Error{"no grasp: an ungrasped cloth falls without bound"};
  std::vector<bool> held(component_count_, false);
  for (size_t k = 0; k < grasps.size(); ++k) {
    const auto& g = grasps[k];
    if (g.vertex < 0 || g.vertex >= vertex_count_) {
      return Error{
          cat("grasp ", k, ": vertex ", g.vertex, " out of range [0, ", vertex_count_, ")")};
    }
    if (!g.position_m.allFinite()) return Error{cat("grasp ", k, ": position is not finite")};
    for (size_t j = 0; j < k; ++j) {
      if (grasps[j].vertex == g.vertex && (grasps[j].position_m - g.position_m).norm() > 1e-12) {
        return Error{
            cat("grasps ", j, " and ", k, " hold vertex ", g.vertex, " at two different points")};
      }
    }
    held[component_[g.vertex]] = true;
  }
  for (int c = 0; c < component_count_; ++c) {
    if (!held[c]) {
      int example = 0;
      while (component_[example] != c) ++example;
      return Error{cat("the piece of cloth containing vertex ", example,
                       " is not grasped: it would fall without bound")};
    }
  }
  return {};
}

}  // namespace unfurl::sim
