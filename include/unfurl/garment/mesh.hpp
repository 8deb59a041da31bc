// A triangle mesh with its rest shape: what the simulator, the world and the planner share.
//
// Vertex ids are 0-based in storage order (OBJ order for meshes read from files). The rest shape
// is flat per triangle (each triangle's deformation gradient is measured in its own plane); for
// garments the whole rest shape is the flat two-sided layout, with front and back sheets
// coincident in the plane.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"

namespace unfurl::garment {

struct Mesh {
  Eigen::Matrix3Xd rest_m;                    // rest positions, one column per vertex
  std::vector<std::array<int, 3>> triangles;  // vertex ids, counter-clockwise seen from outside

  int vertex_count() const { return static_cast<int>(rest_m.cols()); }
  int triangle_count() const { return static_cast<int>(triangles.size()); }
  double rest_area_m2() const;
};

// Checks what every consumer relies on and says what is wrong and where (`source` names the
// file or the generator): ids in range, no repeated vertex in a triangle, no triangle of
// (near-)zero area, every vertex used, no edge shared by more than two triangles.
Status validate(const Mesh& mesh, const std::string& source);

// Reads `v x y z` and `f a b c` lines (1-based, `a/t/n` forms and negative indices accepted;
// polygons are rejected, not triangulated) and validates the result.
Result<Mesh> read_obj(const std::string& path);
// Writes the mesh with `positions` (default: the rest shape) atomically.
Status write_obj(const std::string& path, const Mesh& mesh,
                 const Eigen::Matrix3Xd* positions = nullptr);
std::string to_obj(const Mesh& mesh, const Eigen::Matrix3Xd& positions);

}  // namespace unfurl::garment
