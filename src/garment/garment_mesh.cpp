#include "unfurl/garment/garment_mesh.hpp"

#include <algorithm>
#include <stdexcept>

#include "unfurl/core/strings.hpp"

namespace unfurl::garment {

std::string_view to_string(Sheet sheet) {
  switch (sheet) {
    case Sheet::outline:
      return "outline";
    case Sheet::front:
      return "front";
    case Sheet::back:
      return "back";
  }
  return "?";
}

GarmentMesh make_two_sided(const PlanarMesh& planar) {
  const int boundary = planar.boundary_count;
  const int interior = planar.point_count() - boundary;
  const int n = boundary + 2 * interior;
  GarmentMesh out;
  out.outline_vertex_count = boundary;
  out.interior_vertex_count = interior;
  out.rest_uv_m.resize(2, n);
  out.mesh.rest_m.setZero(3, n);
  out.sheet.resize(n);
  for (int k = 0; k < planar.point_count(); ++k) {
    const bool on_outline = k < boundary;
    out.rest_uv_m.col(k) = planar.points_m[k];
    out.sheet[k] = on_outline ? Sheet::outline : Sheet::front;
    if (!on_outline) {
      out.rest_uv_m.col(k + interior) = planar.points_m[k];
      out.sheet[k + interior] = Sheet::back;
    }
  }
  out.mesh.rest_m.topRows(2) = out.rest_uv_m;
  const auto back_id = [&](int k) { return k < boundary ? k : k + interior; };
  out.mesh.triangles.reserve(2 * planar.triangles.size());
  for (const auto& t : planar.triangles) out.mesh.triangles.push_back(t);
  for (const auto& t : planar.triangles) {
    // Mirror winding: the back sheet's normal is −z, so the closed surface faces outward.
    out.mesh.triangles.push_back({back_id(t[0]), back_id(t[2]), back_id(t[1])});
  }
  return out;
}

Result<GarmentMesh> build_garment_mesh(const GarmentSpec& spec, double max_triangle_area_m2) {
  if (!(max_triangle_area_m2 >= 1e-4 && max_triangle_area_m2 <= 1.0)) {
    return Error{cat(spec.source, ": max triangle area ", max_triangle_area_m2 * 1e4,
                     " cm² is outside [1, 10000] cm²")};
  }
  auto outline = make_outline(spec);
  if (!outline) return outline.error();
  auto planar = triangulate_polygon(outline->polygon_m, max_triangle_area_m2);
  if (!planar) return Error{cat(spec.source, ": ", planar.error().message)};
  GarmentMesh garment = make_two_sided(*planar);
  garment.id = spec.id;
  garment.type = spec.type;
  garment.max_triangle_area_m2 = max_triangle_area_m2;
  for (const auto& [name, corner] : outline->landmarks) {
    garment.landmarks[name] = planar->corner_ids.at(corner);
  }
  garment.desired = {garment.landmarks.at(spec.desired[0]), garment.landmarks.at(spec.desired[1])};
  garment.outline = std::move(outline).value();
  if (auto status = validate(garment.mesh, cat(spec.source, " (two-sided mesh)")); !status) {
    throw std::logic_error(status.error().message);
  }
  return garment;
}

Result<GarmentMesh> build_garment_mesh_near(const GarmentSpec& spec, int target_triangles) {
  if (target_triangles < 8) {
    return Error{cat(spec.source, ": target triangle count ", target_triangles, " is below 8")};
  }
  auto outline = make_outline(spec);
  if (!outline) return outline.error();
  auto clamp_area = [](double a) { return std::clamp(a, 1e-4, 1.0); };
  // Two sheets of the outline, triangles averaging half the bound.
  double bound = clamp_area(4.0 * outline->area_m2() / target_triangles);
  auto first = build_garment_mesh(spec, bound);
  if (!first) return first.error();
  const double ratio = double(first->mesh.triangle_count()) / target_triangles;
  if (ratio > 0.87 && ratio < 1.15) return first;
  bound = clamp_area(bound * ratio);
  return build_garment_mesh(spec, bound);
}

}  // namespace unfurl::garment
