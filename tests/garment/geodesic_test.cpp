#include "unfurl/garment/geodesic.hpp"

#include <gtest/gtest.h>

#include <random>

#include "unfurl/garment/garment_mesh.hpp"

namespace unfurl::garment {
namespace {

// The planar mesh of a polygon as a single flat sheet (open surface, boundary included).
Mesh single_sheet(const std::vector<Eigen::Vector2d>& polygon, double max_area_m2) {
  auto planar = triangulate_polygon(polygon, max_area_m2);
  EXPECT_TRUE(planar);
  Mesh mesh;
  mesh.rest_m.setZero(3, planar->point_count());
  for (int k = 0; k < planar->point_count(); ++k)
    mesh.rest_m.topRows(2).col(k) = planar->points_m[k];
  mesh.triangles = planar->triangles;
  return mesh;
}

const std::vector<Eigen::Vector2d> kRectangle = {{0, 0}, {0.3, 0}, {0.3, 0.2}, {0, 0.2}};

TEST(Geodesic, FlatConvexSheetIsEuclidean) {
  const Mesh mesh = single_sheet(kRectangle, 15e-4);
  ASSERT_GT(mesh.vertex_count(), 30);
  auto d = geodesic_distances(mesh);
  ASSERT_TRUE(d) << d.error().message;
  double worst = 0;
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    for (int j = 0; j < mesh.vertex_count(); ++j) {
      worst =
          std::max(worst, std::abs((*d)(i, j) - (mesh.rest_m.col(i) - mesh.rest_m.col(j)).norm()));
    }
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(Geodesic, NonConvexSheetGoesRoundTheCorner) {
  // L-shape: from the end of one arm to the end of the other the path bends at the reflex corner.
  const std::vector<Eigen::Vector2d> l_shape = {{0, 0},     {0.3, 0},   {0.3, 0.1},
                                                {0.1, 0.1}, {0.1, 0.3}, {0, 0.3}};
  auto planar = triangulate_polygon(l_shape, 10e-4);
  ASSERT_TRUE(planar);
  const Mesh mesh = single_sheet(l_shape, 10e-4);
  const int arm_end = planar->corner_ids[2], other_end = planar->corner_ids[4];
  auto row = geodesic_distances_from(mesh, arm_end);
  ASSERT_TRUE(row) << row.error().message;
  const double via_corner = (l_shape[2] - l_shape[3]).norm() + (l_shape[3] - l_shape[4]).norm();
  EXPECT_NEAR((*row)(other_end), via_corner, 1e-9);
  EXPECT_GT((*row)(other_end), (l_shape[2] - l_shape[4]).norm() + 0.05);
}

class TwoSidedTowel : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    GarmentSpec spec;
    spec.id = "small_towel";
    spec.type = GarmentType::towel;
    spec.measurements_m = {{"width_m", 0.3}, {"length_m", 0.4}};
    spec.desired = {"top_left", "top_right"};
    spec.source = "small_towel";
    auto built = build_garment_mesh(spec);
    ASSERT_TRUE(built) << built.error().message;
    garment_ = new GarmentMesh(std::move(built).value());
    auto d = geodesic_distances(garment_->mesh);
    ASSERT_TRUE(d) << d.error().message;
    distances_ = new Eigen::MatrixXd(std::move(d).value());
  }
  static void TearDownTestSuite() {
    delete garment_;
    delete distances_;
  }
  static GarmentMesh* garment_;
  static Eigen::MatrixXd* distances_;
};
GarmentMesh* TwoSidedTowel::garment_ = nullptr;
Eigen::MatrixXd* TwoSidedTowel::distances_ = nullptr;

TEST_F(TwoSidedTowel, SymmetricWithZeroDiagonal) {
  const Eigen::MatrixXd& d = *distances_;
  const int n = garment_->mesh.vertex_count();
  ASSERT_EQ(d.rows(), n);
  EXPECT_EQ(d, d.transpose());
  for (int i = 0; i < n; ++i) ASSERT_EQ(d(i, i), 0.0);
  // The raw single-source rows agree both ways (the matrix is symmetrised, the rows are not).
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, n - 1);
  for (int trial = 0; trial < 20; ++trial) {
    const int i = pick(rng), j = pick(rng);
    auto from_i = geodesic_distances_from(garment_->mesh, i);
    auto from_j = geodesic_distances_from(garment_->mesh, j);
    ASSERT_TRUE(from_i && from_j);
    EXPECT_NEAR((*from_i)(j), (*from_j)(i), 1e-9) << i << " " << j;
    EXPECT_NEAR((*from_i)(j), d(i, j), 1e-9);
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i != j) {
        ASSERT_GT(d(i, j), 0) << i << " " << j;
      }
    }
  }
}

TEST_F(TwoSidedTowel, PoolGivesTheSerialResult) {
  ThreadPool pool(2);
  auto parallel = geodesic_distances(garment_->mesh, &pool);
  ASSERT_TRUE(parallel) << parallel.error().message;
  EXPECT_EQ(*parallel, *distances_);
}

TEST_F(TwoSidedTowel, TriangleInequalityOnRandomTriples) {
  const Eigen::MatrixXd& d = *distances_;
  std::mt19937 rng(42);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(d.rows()) - 1);
  for (int trial = 0; trial < 20000; ++trial) {
    const int i = pick(rng), j = pick(rng), k = pick(rng);
    ASSERT_LE(d(i, k), d(i, j) + d(j, k) + 1e-9) << i << " " << j << " " << k;
  }
}

TEST_F(TwoSidedTowel, EdgeGraphOverestimatesAndNeverUnderestimates) {
  const Eigen::MatrixXd& exact = *distances_;
  const Eigen::MatrixXd graph = edge_graph_distances(garment_->mesh);
  const Eigen::MatrixXd excess = graph - exact;
  double lowest = 0, highest = 0;
  for (Eigen::Index k = 0; k < excess.size(); ++k) {
    lowest = std::min(lowest, excess.data()[k]);
    highest = std::max(highest, excess.data()[k]);
  }
  EXPECT_GE(lowest, -1e-9);
  EXPECT_GT(highest, 0.005);  // centimetres on a 30 × 40 cm towel
  // Along an edge both agree exactly.
  const auto& t = garment_->mesh.triangles[0];
  EXPECT_NEAR(graph(t[0], t[1]), exact(t[0], t[1]), 1e-12);
}

TEST_F(TwoSidedTowel, FrontToBackGoesRoundTheEdge) {
  const GarmentMesh& g = *garment_;
  const int b = g.outline_vertex_count, in = g.interior_vertex_count;
  ASSERT_GT(in, 10);
  const double half_w = 0.15, length = 0.4;
  for (int k = b; k < b + in; ++k) {
    const Eigen::Vector2d p = g.rest_uv_m.col(k);
    const double to_edge = std::min({p.x() + half_w, half_w - p.x(), p.y(), length - p.y()});
    const double round_trip = (*distances_)(k, k + in);
    // Coincident in space, but the surface path leaves the front, turns round the outline and
    // comes back on the back sheet.
    EXPECT_EQ((g.mesh.rest_m.col(k) - g.mesh.rest_m.col(k + in)).norm(), 0);
    EXPECT_GT(round_trip, 0.001);
    EXPECT_NEAR(round_trip, 2 * to_edge, 1e-9) << "vertex " << k << " at " << p.transpose();
  }
}

TEST(Geodesic, RejectsNonManifoldMeshAndBadSource) {
  Mesh mesh;
  mesh.rest_m.setZero(3, 5);
  mesh.rest_m.col(1) << 1, 0, 0;
  mesh.rest_m.col(2) << 0, 1, 0;
  mesh.rest_m.col(3) << 0, -1, 0;
  mesh.rest_m.col(4) << 0, 0, 1;
  // Three triangles on edge 0-1.
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  EXPECT_FALSE(geodesic_distances_from(mesh, 0));
  EXPECT_FALSE(geodesic_distances(mesh));
  mesh.triangles = {{0, 1, 2}};
  EXPECT_FALSE(geodesic_distances_from(mesh, 7));
}

}  // namespace
}  // namespace unfurl::garment
