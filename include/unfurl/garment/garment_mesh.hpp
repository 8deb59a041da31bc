// Planar triangulation of a garment outline and the two-sided 3D mesh built from it (§VII-A:
// "an initial planar mesh with triangle areas constrained to 15 cm² ... converted into a full
// two-sided 3D mesh").
//
// Vertex layout of a GarmentMesh: ids [0, B) are the outline vertices in counter-clockwise
// order starting at outline polygon vertex 0 (corners and the points the mesher put on the
// edges); they are shared by both sheets. Ids [B, B + I) are the front sheet's interior vertices,
// [B + I, B + 2I) the back sheet's copies of them, in the same order. The rest shape is flat:
// every vertex at (u, v, 0), front and back coincident. Front triangles are counter-clockwise
// seen from +z, back triangles mirror-wound (seen from −z), so the surface is closed, oriented
// outward and every edge is in exactly two triangles.
//
// Example usage:
//   auto spec = load_garment(path);
//   auto garment = build_garment_mesh(*spec);  // 15 cm² bound
//   int left = garment->desired[0];            // vertex id of e.g. left_shoulder
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/mesh.hpp"
#include "unfurl/garment/outline.hpp"

namespace unfurl::garment {

// The paper's bound (§VII-A).
inline constexpr double kDefaultMaxTriangleArea_m2 = 15e-4;

// A constrained Delaunay triangulation of a simple polygon's interior.
struct PlanarMesh {
  std::vector<Eigen::Vector2d> points_m;      // [0, boundary_count) on the boundary, in order
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise
  int boundary_count = 0;
  std::vector<int> corner_ids;  // polygon vertex k is point corner_ids[k]

  int point_count() const { return static_cast<int>(points_m.size()); }
  double max_triangle_area_m2() const;
};

// Refines with CGAL's Delaunay mesher until no triangle is larger than `max_triangle_area_m2`
// (and no angle is below ~20.7°, CGAL's default shape bound) and, when `no_chords`, no interior
// edge joins two boundary points (a two-sided mesh needs that: such an edge would be shared by
// four triangles). The polygon must pass check_simple_polygon. Boundary points start at polygon
// vertex 0 and run counter-clockwise; interior points are sorted top to bottom, then left to right.
Result<PlanarMesh> triangulate_polygon(const std::vector<Eigen::Vector2d>& polygon_m,
                                       double max_triangle_area_m2, bool no_chords = true);

enum class Sheet : std::uint8_t {
  outline,  // on the boundary, shared by front and back
  front,    // interior, front sheet (normal +z)
  back,     // interior, back sheet (normal −z)
};
std::string_view to_string(Sheet sheet);

struct GarmentMesh {
  std::string id;
  GarmentType type = GarmentType::towel;
  Mesh mesh;                             // the two-sided rest shape (z = 0)
  std::vector<Sheet> sheet;              // per vertex
  Eigen::Matrix2Xd rest_uv_m;            // per vertex, the 2D outline coordinates (= rest_m x, y)
  std::map<std::string, int> landmarks;  // landmark name → vertex id (outline vertices)
  std::array<int, 2> desired{};          // vertex ids of spec.desired
  Outline outline;
  int outline_vertex_count = 0;                              // B
  int interior_vertex_count = 0;                             // I (per sheet)
  double max_triangle_area_m2 = kDefaultMaxTriangleArea_m2;  // the bound it was built with
};

// Fails when the outline fails or max_triangle_area_m2 is not in [1 cm², 1 m²] (a smaller bound
// makes meshes the simulator cannot afford, a larger one is no mesh at all).
Result<GarmentMesh> build_garment_mesh(const GarmentSpec& spec,
                                       double max_triangle_area_m2 = kDefaultMaxTriangleArea_m2);

// The mesh whose triangle count is near `target_triangles` (within ~15%): the area bound is
// derived from the outline's area (the mesher's triangles average about half the bound) and
// corrected once from the first result. For the paper's problem size (~300 triangles), which an
// adult garment reaches at ~50–60 cm², not at 15 cm².
Result<GarmentMesh> build_garment_mesh_near(const GarmentSpec& spec, int target_triangles);

// The two-sided mesh of a planar mesh, laid out as described above (for tests and tools that
// start from a polygon rather than a spec).
GarmentMesh make_two_sided(const PlanarMesh& planar);

}  // namespace unfurl::garment
