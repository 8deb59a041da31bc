#include "test_meshes.hpp"

#include <vector>

namespace unfurl::sim::testing {

garment::Mesh flat_grid(double width_m, double height_m, int nx, int ny) {
  garment::Mesh mesh;
  mesh.rest_m.resize(3, (nx + 1) * (ny + 1));
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      mesh.rest_m.col(j * (nx + 1) + i) << width_m * i / nx, height_m * j / ny, 0.0;
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      // Alternate the diagonal so the grid has no preferred direction, except that in corner
      // cells it must reach the interior vertex: a triangle with three boundary vertices would be
      // duplicated by the back sheet of two_sided_grid (a non-manifold mesh).
      bool diagonal_ad = (i + j) % 2 == 0;
      if ((i == 0) == (j == 0) && (i == 0 || i == nx - 1) && (j == 0 || j == ny - 1)) {
        diagonal_ad = (i == 0 && j == 0) || (i == nx - 1 && j == ny - 1);
      } else if ((i == nx - 1 && j == 0) || (i == 0 && j == ny - 1)) {
        diagonal_ad = false;
      }
      if (diagonal_ad) {
        mesh.triangles.push_back({a, b, d});
        mesh.triangles.push_back({a, d, c});
      } else {
        mesh.triangles.push_back({a, b, c});
        mesh.triangles.push_back({b, d, c});
      }
    }
  }
  return mesh;
}

garment::Mesh two_sided_grid(double width_m, double height_m, int nx, int ny) {
  garment::Mesh front = flat_grid(width_m, height_m, nx, ny);
  const int n_front = front.vertex_count();
  std::vector<int> back_id(n_front);
  std::vector<Eigen::Vector3d> extra;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const int v = j * (nx + 1) + i;
      const bool boundary = i == 0 || j == 0 || i == nx || j == ny;
      if (boundary) {
        back_id[v] = v;
      } else {
        back_id[v] = n_front + static_cast<int>(extra.size());
        extra.push_back(front.rest_m.col(v));
      }
    }
  }
  garment::Mesh mesh;
  mesh.rest_m.resize(3, n_front + static_cast<int>(extra.size()));
  mesh.rest_m.leftCols(n_front) = front.rest_m;
  for (size_t k = 0; k < extra.size(); ++k) mesh.rest_m.col(n_front + k) = extra[k];
  mesh.triangles = front.triangles;
  for (const auto& t : front.triangles) {
    mesh.triangles.push_back({back_id[t[0]], back_id[t[2]], back_id[t[1]]});  // outward normal
  }
  return mesh;
}

}  // namespace unfurl::sim::testing
