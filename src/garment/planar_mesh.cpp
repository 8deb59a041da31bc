// The only translation unit with CGAL's 2D mesher (it compiles slowly).
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "unfurl/core/strings.hpp"
#include "unfurl/garment/garment_mesh.hpp"

namespace unfurl::garment {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Delaunay_mesh_vertex_base_2<Kernel>;
using FaceBase = CGAL::Delaunay_mesh_face_base_2<Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<Cdt>;
using Point = Cdt::Point;
using VertexHandle = Cdt::Vertex_handle;

// CGAL's shape bound: B = sin²(smallest angle), 0.125 ↔ 20.7°, the mesher's proven default.
constexpr double kShapeBound = 0.125;

double area(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()));
}

bool on_boundary(const Cdt& cdt, VertexHandle v) {
  return cdt.are_there_incident_constraints(v);
}

// Interior edges of the domain whose two ends are on the boundary.
std::vector<Point> chord_midpoints(const Cdt& cdt) {
  std::vector<Point> midpoints;
  for (auto edge = cdt.finite_edges_begin(); edge != cdt.finite_edges_end(); ++edge) {
    const auto face = edge->first;
    const int i = edge->second;
    if (cdt.is_constrained(*edge)) continue;
    const auto mirror = face->neighbor(i);
    if (!face->is_in_domain() || cdt.is_infinite(mirror) || !mirror->is_in_domain()) continue;
    const VertexHandle a = face->vertex(Cdt::cw(i)), b = face->vertex(Cdt::ccw(i));
    if (on_boundary(cdt, a) && on_boundary(cdt, b)) {
      midpoints.push_back(CGAL::midpoint(a->point(), b->point()));
    }
  }
  return midpoints;
}

// The faces reachable from the infinite face without crossing a constraint are outside; the
// rest is the polygon. (The mesher marks its own faces; points inserted afterwards need this.)
void mark_domain(Cdt& cdt) {
  for (auto face = cdt.all_faces_begin(); face != cdt.all_faces_end(); ++face) {
    face->set_in_domain(true);
  }
  std::vector<Cdt::Face_handle> stack = {cdt.infinite_face()};
  cdt.infinite_face()->set_in_domain(false);
  while (!stack.empty()) {
    const auto face = stack.back();
    stack.pop_back();
    for (int i = 0; i < 3; ++i) {
      const auto next = face->neighbor(i);
      if (next->is_in_domain() && !face->is_constrained(i)) {
        next->set_in_domain(false);
        stack.push_back(next);
      }
    }
  }
}

}  // namespace

double PlanarMesh::max_triangle_area_m2() const {
  double largest = 0;
  for (const auto& t : triangles) {
    largest = std::max(largest, area(points_m[t[0]], points_m[t[1]], points_m[t[2]]));
  }
  return largest;
}

Result<PlanarMesh> triangulate_polygon(const std::vector<Eigen::Vector2d>& polygon_m,
                                       double max_triangle_area_m2, bool no_chords) {
  if (!(max_triangle_area_m2 > 0) || !std::isfinite(max_triangle_area_m2)) {
    return Error{cat("triangulate_polygon: max_triangle_area_m2 must be positive, got ",
                     max_triangle_area_m2)};
  }
  const int corners = static_cast<int>(polygon_m.size());
  Cdt cdt;
  std::vector<VertexHandle> corner_handles;
  for (const auto& p : polygon_m) corner_handles.push_back(cdt.insert(Point(p.x(), p.y())));
  for (int k = 0; k < corners; ++k) {
    cdt.insert_constraint(corner_handles[k], corner_handles[(k + 1) % corners]);
  }
  // CGAL bounds the longest edge, not the area. A triangle whose longest edge is L has at most
  // the area √3/4·L² of the equilateral one, so L = sqrt(4A/√3) is the loosest edge bound that
  // guarantees area ≤ A.
  const double edge_bound_m = std::sqrt(4 * max_triangle_area_m2 / std::sqrt(3.0));
  const Criteria criteria(kShapeBound, edge_bound_m);
  // Without seeds the domain is the bounded region enclosed by the constraints: the polygon.
  CGAL::refine_Delaunay_mesh_2(cdt, criteria);
  if (no_chords) {
    // A point inserted into a Delaunay triangulation only gets edges to itself, so splitting the
    // chords at their midpoints creates no new chord and never enlarges a triangle. Refining
    // again afterwards would (it splits boundary edges near acute corners without end), so the
    // split triangles keep whatever angles they get.
    for (int round = 0;; ++round) {
      const std::vector<Point> midpoints = chord_midpoints(cdt);
      if (midpoints.empty()) break;
      if (round == 3) throw std::logic_error("triangulate_polygon: chord splitting does not end");
      for (const auto& m : midpoints) cdt.insert(m);
      mark_domain(cdt);
    }
  }

  // Walk the boundary counter-clockwise from corner 0: the in-domain face on the left of each
  // constrained edge gives the next boundary vertex.
  std::map<VertexHandle, VertexHandle> next_on_boundary;
  for (auto face = cdt.finite_faces_begin(); face != cdt.finite_faces_end(); ++face) {
    if (!face->is_in_domain()) continue;
    for (int i = 0; i < 3; ++i) {
      if (face->is_constrained(i)) {
        next_on_boundary[face->vertex(Cdt::ccw(i))] = face->vertex(Cdt::cw(i));
      }
    }
  }
  PlanarMesh mesh;
  std::map<VertexHandle, int> id;
  for (VertexHandle v = corner_handles[0];;) {
    id[v] = static_cast<int>(mesh.points_m.size());
    mesh.points_m.emplace_back(v->point().x(), v->point().y());
    const auto next = next_on_boundary.find(v);
    if (next == next_on_boundary.end()) {
      throw std::logic_error("triangulate_polygon: boundary walk left the boundary");
    }
    v = next->second;
    if (v == corner_handles[0]) break;
    if (id.count(v)) throw std::logic_error("triangulate_polygon: boundary walk loops");
  }
  mesh.boundary_count = static_cast<int>(mesh.points_m.size());
  if (mesh.boundary_count != static_cast<int>(next_on_boundary.size())) {
    throw std::logic_error("triangulate_polygon: boundary is not one loop");
  }
  for (const auto& handle : corner_handles) mesh.corner_ids.push_back(id.at(handle));

  std::vector<VertexHandle> interior;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    if (!id.count(v)) interior.push_back(v);
  }
  std::sort(interior.begin(), interior.end(), [](VertexHandle a, VertexHandle b) {
    if (a->point().y() != b->point().y()) return a->point().y() > b->point().y();
    return a->point().x() < b->point().x();
  });
  for (const auto& v : interior) {
    id[v] = static_cast<int>(mesh.points_m.size());
    mesh.points_m.emplace_back(v->point().x(), v->point().y());
  }
  for (auto face = cdt.finite_faces_begin(); face != cdt.finite_faces_end(); ++face) {
    if (!face->is_in_domain()) continue;
    mesh.triangles.push_back(
        {id.at(face->vertex(0)), id.at(face->vertex(1)), id.at(face->vertex(2))});
  }
  std::sort(mesh.triangles.begin(), mesh.triangles.end());
  // Every vertex must be used: a Steiner point outside the domain would be a mesher bug.
  std::vector<bool> used(mesh.points_m.size(), false);
  for (const auto& t : mesh.triangles) {
    for (int k : t) used[k] = true;
  }
  if (std::find(used.begin(), used.end(), false) != used.end()) {
    throw std::logic_error("triangulate_polygon: a mesher vertex is in no triangle");
  }
  const double largest = mesh.max_triangle_area_m2();
  if (largest > max_triangle_area_m2 * (1 + 1e-9)) {
    throw std::logic_error(cat("triangulate_polygon: triangle of ", largest,
                               " m² exceeds the bound ", max_triangle_area_m2, " m²"));
  }
  return mesh;
}

}  // namespace unfurl::garment
