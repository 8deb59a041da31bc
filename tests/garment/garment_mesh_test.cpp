#include "unfurl/garment/garment_mesh.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>

namespace unfurl::garment {

// Test names and failure messages show the garment's id, not its bytes.
void PrintTo(const GarmentSpec& spec, std::ostream* out) {
  *out << spec.id;
}

namespace {

// One article per type, the shipped test set's measurements.
std::vector<GarmentSpec> one_per_type() {
  const auto make = [](std::string id, GarmentType type, std::map<std::string, double> m,
                       std::array<std::string, 2> desired) {
    GarmentSpec spec;
    spec.id = id;
    spec.type = type;
    spec.measurements_m = std::move(m);
    spec.desired = std::move(desired);
    spec.source = id + ".yaml";
    return spec;
  };
  return {
      make("tshirt", GarmentType::short_sleeve_shirt,
           {{"chest_width_m", 0.52}, {"body_length_m", 0.72}, {"sleeve_length_m", 0.20}},
           {"left_shoulder", "right_shoulder"}),
      make("sweater", GarmentType::long_sleeve_shirt,
           {{"chest_width_m", 0.56}, {"body_length_m", 0.70}, {"sleeve_length_m", 0.62}},
           {"left_shoulder", "right_shoulder"}),
      make("jeans", GarmentType::pants,
           {{"waist_width_m", 0.41}, {"outseam_m", 1.06}, {"inseam_m", 0.81}},
           {"left_waist", "right_waist"}),
      make("skirt", GarmentType::skirt,
           {{"waist_width_m", 0.36}, {"hem_width_m", 0.56}, {"length_m", 0.55}},
           {"left_waist", "right_waist"}),
      make("towel", GarmentType::towel, {{"width_m", 0.5}, {"length_m", 0.9}},
           {"top_left", "top_right"}),
      make("bodysuit", GarmentType::infant_bodysuit,
           {{"chest_width_m", 0.23}, {"body_length_m", 0.40}, {"sleeve_length_m", 0.08}},
           {"left_shoulder", "right_shoulder"}),
      make("infant_pants", GarmentType::infant_pants,
           {{"waist_width_m", 0.21}, {"outseam_m", 0.42}, {"inseam_m", 0.24}},
           {"left_waist", "right_waist"}),
  };
}

class EveryType : public ::testing::TestWithParam<GarmentSpec> {};

TEST_P(EveryType, ClosedTwoSidedManifoldWithinBounds) {
  const GarmentSpec& spec = GetParam();
  auto built = build_garment_mesh(spec);
  ASSERT_TRUE(built) << built.error().message;
  const GarmentMesh& g = *built;
  const Mesh& mesh = g.mesh;
  ASSERT_TRUE(validate(mesh, spec.id));
  const int n = mesh.vertex_count();
  ASSERT_EQ(n, g.outline_vertex_count + 2 * g.interior_vertex_count);
  ASSERT_EQ(static_cast<int>(g.sheet.size()), n);
  ASSERT_EQ(g.rest_uv_m.cols(), n);

  // Closed: every edge in exactly two triangles, once in each direction (consistent winding).
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  }
  for (const auto& [edge, count] : directed) {
    EXPECT_EQ(count, 1) << edge.first << "-" << edge.second;
    EXPECT_EQ(directed.count({edge.second, edge.first}), 1u) << edge.first << "-" << edge.second;
  }
  // A closed genus-0 surface: V − E + F = 2.
  EXPECT_EQ(n - static_cast<int>(directed.size()) / 2 + mesh.triangle_count(), 2);

  // Flat rest shape; front and back coincide; normals +z on the front, −z on the back.
  for (int k = 0; k < n; ++k) ASSERT_EQ(mesh.rest_m(2, k), 0.0) << k;
  EXPECT_EQ(Eigen::Matrix2Xd(mesh.rest_m.topRows(2)), g.rest_uv_m);
  const int b = g.outline_vertex_count, in = g.interior_vertex_count;
  for (int k = 0; k < n; ++k) {
    const Sheet expected = k < b ? Sheet::outline : (k < b + in ? Sheet::front : Sheet::back);
    ASSERT_EQ(g.sheet[k], expected) << k;
    if (expected == Sheet::front) {
      EXPECT_EQ(g.rest_uv_m.col(k), g.rest_uv_m.col(k + in));
    }
  }
  int front = 0, back = 0;
  double largest_m2 = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d normal = (mesh.rest_m.col(t[1]) - mesh.rest_m.col(t[0]))
                                       .cross(mesh.rest_m.col(t[2]) - mesh.rest_m.col(t[0]));
    largest_m2 = std::max(largest_m2, 0.5 * normal.norm());
    const bool has_back =
        std::any_of(t.begin(), t.end(), [&](int v) { return g.sheet[v] == Sheet::back; });
    const bool has_front =
        std::any_of(t.begin(), t.end(), [&](int v) { return g.sheet[v] == Sheet::front; });
    ASSERT_FALSE(has_front && has_back);
    ASSERT_FALSE(!has_front && !has_back) << "a triangle of outline vertices only";
    (normal.z() > 0 ? front : back) += 1;
    EXPECT_EQ(normal.z() > 0, has_front);
  }
  EXPECT_EQ(front, back);
  EXPECT_LE(largest_m2, kDefaultMaxTriangleArea_m2 * (1 + 1e-9));

  // Area: both sheets, exactly twice the outline.
  EXPECT_NEAR(mesh.rest_area_m2(), 2 * g.outline.area_m2(), 1e-9);
  // Triangle count: the mean triangle is between a quarter of the bound and the bound itself
  // (CGAL's refinement leaves most triangles well below the bound; see docs/garments.md).
  const double outline_m2 = g.outline.area_m2();
  EXPECT_GE(mesh.triangle_count(), 2 * outline_m2 / kDefaultMaxTriangleArea_m2);
  EXPECT_LE(mesh.triangle_count(), 2 * outline_m2 / (kDefaultMaxTriangleArea_m2 / 4));

  // Landmarks are distinct outline vertices at the outline's corners.
  std::set<int> ids;
  for (const auto& [name, id] : g.landmarks) {
    ASSERT_LT(id, b) << name;
    ids.insert(id);
    const Eigen::Vector2d corner = g.outline.polygon_m.at(g.outline.landmarks.at(name));
    EXPECT_EQ(g.rest_uv_m.col(id), corner) << name;
  }
  EXPECT_EQ(ids.size(), g.landmarks.size());
  EXPECT_EQ(g.landmarks.size(), landmark_names(spec.type).size());
  EXPECT_EQ(g.desired[0], g.landmarks.at(spec.desired[0]));
  EXPECT_EQ(g.desired[1], g.landmarks.at(spec.desired[1]));
  // The desired pair is at the top (shoulders, waist corners, top corners).
  double top = -1;
  for (int k = 0; k < n; ++k) top = std::max(top, g.rest_uv_m(1, k));
  EXPECT_GT(g.rest_uv_m(1, g.desired[0]), top - 0.1);
  EXPECT_LT(g.rest_uv_m(0, g.desired[0]), 0);
  EXPECT_GT(g.rest_uv_m(0, g.desired[1]), 0);
}

INSTANTIATE_TEST_SUITE_P(Garments, EveryType, ::testing::ValuesIn(one_per_type()),
                         [](const auto& info) { return info.param.id; });

TEST(GarmentMesh, SmallerBoundMeansMoreTrianglesAndIsHonoured) {
  const GarmentSpec towel = one_per_type()[4];
  int previous = 0;
  for (double bound_m2 : {60e-4, 30e-4, 15e-4, 8e-4}) {
    auto g = build_garment_mesh(towel, bound_m2);
    ASSERT_TRUE(g) << g.error().message;
    EXPECT_GT(g->mesh.triangle_count(), previous);
    previous = g->mesh.triangle_count();
    EXPECT_EQ(g->max_triangle_area_m2, bound_m2);
    for (const auto& t : g->mesh.triangles) {
      const Eigen::Vector3d e1 = g->mesh.rest_m.col(t[1]) - g->mesh.rest_m.col(t[0]);
      const Eigen::Vector3d e2 = g->mesh.rest_m.col(t[2]) - g->mesh.rest_m.col(t[0]);
      ASSERT_LE(0.5 * e1.cross(e2).norm(), bound_m2 * (1 + 1e-9));
    }
  }
  EXPECT_FALSE(build_garment_mesh(towel, 0.5e-4));
  EXPECT_FALSE(build_garment_mesh(towel, 0));
}

TEST(GarmentMesh, MeshingIsDeterministic) {
  const GarmentSpec shirt = one_per_type()[0];
  auto a = build_garment_mesh(shirt), b = build_garment_mesh(shirt);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->mesh.triangles, b->mesh.triangles);
  EXPECT_EQ(a->mesh.rest_m, b->mesh.rest_m);
}

TEST(PlanarMesh, NoChordsAndBoundaryInOrder) {
  // An L-shape with a reflex corner and acute-free corners, where ear triangles are likely.
  const std::vector<Eigen::Vector2d> l_shape = {{0, 0},     {0.3, 0},   {0.3, 0.1},
                                                {0.1, 0.1}, {0.1, 0.3}, {0, 0.3}};
  auto planar = triangulate_polygon(l_shape, 10e-4);
  ASSERT_TRUE(planar) << planar.error().message;
  const int b = planar->boundary_count;
  for (const auto& t : planar->triangles) {
    int on_boundary = 0;
    for (int v : t) on_boundary += v < b;
    EXPECT_LT(on_boundary, 3);
    for (int k = 0; k < 3; ++k) {
      const int u = t[k], v = t[(k + 1) % 3];
      if (u < b && v < b) {
        // Only boundary segments may join two boundary points: consecutive ids.
        EXPECT_TRUE((v == (u + 1) % b) || (u == (v + 1) % b)) << u << "-" << v;
      }
    }
  }
  // Boundary points run counter-clockwise along the polygon: the polygon's area back.
  double twice = 0;
  for (int k = 0; k < b; ++k) {
    const auto& p = planar->points_m[k];
    const auto& q = planar->points_m[(k + 1) % b];
    twice += p.x() * q.y() - p.y() * q.x();
  }
  EXPECT_NEAR(twice / 2, 0.3 * 0.1 + 0.1 * 0.2, 1e-12);
  EXPECT_EQ(planar->corner_ids.size(), l_shape.size());
  EXPECT_EQ(planar->corner_ids[0], 0);
  for (size_t k = 0; k < l_shape.size(); ++k) {
    EXPECT_EQ(planar->points_m[planar->corner_ids[k]], l_shape[k]);
  }
  EXPECT_LE(planar->max_triangle_area_m2(), 10e-4);
}

}  // namespace
}  // namespace unfurl::garment
