// Algorithm 2 (§VI) on sheets whose answer is known exactly: a flat sheet, the same sheet folded
// in half (every vertex of the folded-over part lies 2 mm above its mirror image), a crumpled one
// against the literal algorithm, and a two-sided towel.
#include "unfurl/plan/graspable.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_articles.hpp"
#include "test_meshes.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/geodesic.hpp"

namespace unfurl::plan {
namespace {

using testing::grid_sheet;
using testing::require;

constexpr int kCells = 10;
constexpr double kPitchM = 0.04;

struct Sheet {
  garment::Mesh mesh = grid_sheet(kCells, kPitchM);
  Eigen::MatrixXd geodesic_m = require(garment::geodesic_distances(mesh));
};

const Sheet& sheet() {
  static const Sheet cached;
  return cached;
}

// Folds the u > 0 half over onto the u < 0 half, 2 mm above it.
Eigen::Matrix3Xd folded_in_half(const Eigen::Matrix3Xd& rest_m) {
  Eigen::Matrix3Xd out = rest_m;
  for (int v = 0; v < rest_m.cols(); ++v) {
    if (rest_m(0, v) > 1e-9) out.col(v) = Eigen::Vector3d(-rest_m(0, v), rest_m(1, v), 0.002);
  }
  return out;
}

TEST(Graspable, GeodesicsOfTheFlatSheetAreItsEuclideanDistances) {
  const Sheet& s = sheet();
  for (int i = 0; i < s.mesh.vertex_count(); i += 7) {
    for (int j = 0; j < s.mesh.vertex_count(); j += 5) {
      EXPECT_NEAR(s.geodesic_m(i, j), (s.mesh.rest_m.col(i) - s.mesh.rest_m.col(j)).norm(), 1e-6);
    }
  }
}

TEST(Graspable, EveryVertexOfAFlatSheetIsGraspable) {
  const Sheet& s = sheet();
  for (double d2 : {0.01, 0.05, 0.1}) {
    const auto graspable = graspable_vertices(s.geodesic_m, s.mesh.rest_m, {0.1, d2});
    EXPECT_EQ(int(graspable.size()), s.mesh.vertex_count()) << "d2 " << d2;
  }
}

// With d₂ = 1 cm only a vertex's mirror image (2 mm away) is near it, at geodesic distance 2|u|:
// exactly the vertices with 2|u| > d₁ are not graspable, on both layers.
void expect_fold_boundary(double d1) {
  const Sheet& s = sheet();
  const Eigen::Matrix3Xd folded = folded_in_half(s.mesh.rest_m);
  GraspabilityChecker checker(s.geodesic_m, {d1, 0.01});
  const auto& flags = checker.graspable(folded);
  int not_graspable = 0;
  for (int v = 0; v < s.mesh.vertex_count(); ++v) {
    const double u = std::abs(s.mesh.rest_m(0, v));
    EXPECT_EQ(flags[size_t(v)], 2 * u > d1 ? 0 : 1) << "vertex " << v << " at |u| " << u;
    not_graspable += flags[size_t(v)] == 0;
  }
  EXPECT_GT(not_graspable, 0);
}

TEST(Graspable, FoldedSheetLosesTheOverlappedVerticesFartherThanHalfD1FromTheFold) {
  expect_fold_boundary(0.10);
}

TEST(Graspable, ALargerGeodesicThresholdMovesTheBoundaryOut) {
  expect_fold_boundary(0.20);
  expect_fold_boundary(0.05);
}

TEST(Graspable, AEuclideanThresholdBelowTheLayerGapSeesNoOverlap) {
  const Sheet& s = sheet();
  const auto graspable =
      graspable_vertices(s.geodesic_m, folded_in_half(s.mesh.rest_m), {0.10, 0.0019});
  EXPECT_EQ(int(graspable.size()), s.mesh.vertex_count());
}

TEST(Graspable, AgreesWithTheLiteralAlgorithmOnCrumpledSheets) {
  const Sheet& s = sheet();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coordinate(-0.15, 0.15);
  int mixed = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix3Xd positions(3, s.mesh.vertex_count());
    for (int v = 0; v < positions.cols(); ++v) {
      positions.col(v) = Eigen::Vector3d(coordinate(rng), coordinate(rng), coordinate(rng) / 5);
    }
    const GraspabilityThresholds thresholds{0.12, 0.02 + 0.002 * trial};
    GraspabilityChecker checker(s.geodesic_m, thresholds);
    const auto& flags = checker.graspable(positions);
    int count = 0;
    for (int v = 0; v < positions.cols(); ++v) {
      ASSERT_EQ(flags[size_t(v)] == 1, graspable_reference(s.geodesic_m, positions, v, thresholds))
          << "trial " << trial << " vertex " << v;
      count += flags[size_t(v)];
    }
    mixed += count > 0 && count < positions.cols();
  }
  EXPECT_GT(mixed, 10);  // the comparison saw both answers
}

// Two-point hangs lie in the plane x = 0 (so sorting along x alone would see no spread).
TEST(Graspable, AgreesWithTheLiteralAlgorithmOnEveryHangOfTheSmallTowel) {
  const auto& towel = testing::small_towel();
  const GraspabilityThresholds thresholds{0.15, 0.04};
  GraspabilityChecker checker(towel.geodesic_m, thresholds);
  int configurations = 0, not_graspable = 0;
  for (const auto& record : towel.pairs.records) {
    if (record.status != sim::SolveStatus::optimal) continue;
    const Eigen::Matrix3Xd hang =
        Eigen::Map<const Eigen::Matrix3Xf>(record.positions_m.data(), 3, towel.pairs.vertex_count)
            .cast<double>();
    const auto& flags = checker.graspable(hang);
    for (int v = 0; v < hang.cols(); ++v) {
      ASSERT_EQ(flags[size_t(v)] == 1, graspable_reference(towel.geodesic_m, hang, v, thresholds))
          << "pair " << record.first << "," << record.second << " vertex " << v;
      not_graspable += flags[size_t(v)] == 0;
    }
    ++configurations;
  }
  EXPECT_GT(configurations, 1000);
  EXPECT_GT(not_graspable, 0);
}

TEST(Graspable, TwoSidedTowelFlatKeepsItsOutlineButNotItsDeepInterior) {
  const auto spec =
      require(garment::load_garment(testing::source_dir() + "/garments/test/hand_towel.yaml"));
  const auto towel = require(garment::build_garment_mesh_near(spec, 200));
  const auto geodesic_m = require(garment::geodesic_distances(towel.mesh));
  const GraspabilityThresholds thresholds{0.15, 0.04};
  GraspabilityChecker checker(geodesic_m, thresholds);
  const auto& flags = checker.graspable(towel.mesh.rest_m);
  for (int v = 0; v < towel.outline_vertex_count; ++v) EXPECT_EQ(flags[size_t(v)], 1) << v;
  // A front vertex's back copy lies on it, at least 2× its distance to the outline away on the
  // surface (the path must cross the outline).
  const double half_width = 0.25;
  int deep = 0;
  for (int v = towel.outline_vertex_count; v < towel.mesh.vertex_count(); ++v) {
    const Eigen::Vector2d uv = towel.rest_uv_m.col(v);
    const double to_outline = std::min({half_width - std::abs(uv.x()), uv.y(), 0.9 - uv.y()});
    if (2 * to_outline > thresholds.geodesic_m + 0.01) {
      EXPECT_EQ(flags[size_t(v)], 0) << "vertex " << v << " " << to_outline << " m inside";
      ++deep;
    }
  }
  EXPECT_GT(deep, 10);
}

}  // namespace
}  // namespace unfurl::plan
