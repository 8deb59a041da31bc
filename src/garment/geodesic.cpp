// The only translation unit with CGAL's Surface_mesh_shortest_path (it compiles slowly).
#include "unfurl/garment/geodesic.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_shortest_path.h>

#include <limits>
#include <queue>

#include "unfurl/core/strings.hpp"

namespace unfurl::garment {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Traits = CGAL::Surface_mesh_shortest_path_traits<Kernel, SurfaceMesh>;
using ShortestPath = CGAL::Surface_mesh_shortest_path<Traits>;
using VertexIndex = SurfaceMesh::Vertex_index;

// Built from the triangles, so vertex k of `mesh` is vertex k of the surface whatever the
// geometry: coincident front and back points stay different vertices.
Result<SurfaceMesh> to_surface_mesh(const Mesh& mesh) {
  SurfaceMesh surface;
  for (int v = 0; v < mesh.vertex_count(); ++v) {
    surface.add_vertex(Kernel::Point_3(mesh.rest_m(0, v), mesh.rest_m(1, v), mesh.rest_m(2, v)));
  }
  for (int e = 0; e < mesh.triangle_count(); ++e) {
    const auto& t = mesh.triangles[e];
    for (int k : t) {
      if (k < 0 || k >= mesh.vertex_count()) {
        return Error{cat("geodesics: triangle ", e, " has vertex id ", k, " out of range")};
      }
    }
    const auto face = surface.add_face(VertexIndex(t[0]), VertexIndex(t[1]), VertexIndex(t[2]));
    if (face == SurfaceMesh::null_face()) {
      return Error{cat("geodesics: triangle ", e, " (", t[0], " ", t[1], " ", t[2],
                       ") makes the surface non-manifold or inconsistently oriented")};
    }
  }
  for (auto v : surface.vertices()) {
    if (surface.is_isolated(v)) {
      return Error{cat("geodesics: vertex ", static_cast<int>(v), " is in no triangle")};
    }
  }
  return surface;
}

Eigen::VectorXd distances_from(const SurfaceMesh& surface, int source) {
  ShortestPath paths(surface);
  paths.add_source_point(VertexIndex(source));
  paths.build_sequence_tree();
  Eigen::VectorXd row(static_cast<Eigen::Index>(surface.number_of_vertices()));
  for (auto v : surface.vertices()) {
    row(static_cast<Eigen::Index>(v)) = paths.shortest_distance_to_source_points(v).first;
  }
  row(source) = 0;
  return row;
}

}  // namespace

Result<Eigen::VectorXd> geodesic_distances_from(const Mesh& mesh, int source) {
  if (source < 0 || source >= mesh.vertex_count()) {
    return Error{
        cat("geodesics: source vertex ", source, " out of range [0, ", mesh.vertex_count(), ")")};
  }
  auto surface = to_surface_mesh(mesh);
  if (!surface) return surface.error();
  return distances_from(*surface, source);
}

Result<Eigen::MatrixXd> geodesic_distances(const Mesh& mesh, ThreadPool* pool) {
  auto surface = to_surface_mesh(mesh);
  if (!surface) return surface.error();
  const int n = mesh.vertex_count();
  Eigen::MatrixXd distances(n, n);
  // Each source writes only its own column; a ShortestPath only reads the shared surface.
  const auto body = [&](size_t source, size_t) {
    distances.col(static_cast<Eigen::Index>(source)) =
        distances_from(*surface, static_cast<int>(source));
  };
  if (pool) {
    pool->parallel_for(static_cast<size_t>(n), body);
  } else {
    for (int s = 0; s < n; ++s) body(static_cast<size_t>(s), 0);
  }
  Eigen::Index worst_i = 0, worst_j = 0;
  const double asymmetry =
      (distances - distances.transpose()).cwiseAbs().maxCoeff(&worst_i, &worst_j);
  if (!(asymmetry <= 1e-6)) {
    return Error{cat("geodesics: distance ", worst_i, "→", worst_j, " and back differ by ",
                     asymmetry, " m")};
  }
  return Eigen::MatrixXd(0.5 * (distances + distances.transpose()));
}

Eigen::MatrixXd edge_graph_distances(const Mesh& mesh) {
  const int n = mesh.vertex_count();
  std::vector<std::vector<std::pair<int, double>>> neighbours(n);
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      const double length = (mesh.rest_m.col(a) - mesh.rest_m.col(b)).norm();
      // Each interior edge appears in two triangles; a duplicate entry is harmless for Dijkstra.
      neighbours[a].emplace_back(b, length);
      neighbours[b].emplace_back(a, length);
    }
  }
  Eigen::MatrixXd distances =
      Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  for (int source = 0; source < n; ++source) {
    auto column = distances.col(source);
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
    column(source) = 0;
    queue.emplace(0.0, source);
    while (!queue.empty()) {
      const auto [d, v] = queue.top();
      queue.pop();
      if (d > column(v)) continue;
      for (const auto& [w, length] : neighbours[v]) {
        if (d + length < column(w)) {
          column(w) = d + length;
          queue.emplace(column(w), w);
        }
      }
    }
  }
  return distances;
}

}  // namespace unfurl::garment
