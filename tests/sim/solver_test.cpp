// Every backend (IPM on CHOLMOD, Eigen or our supernodal Cholesky, SDPA) against the same
// expectations.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <memory>
#include <random>

#include "test_meshes.hpp"
#include "unfurl/sim/ipm_solver.hpp"
#include "unfurl/sim/sdpa_solver.hpp"

namespace unfurl::sim {
namespace {

constexpr double kSigma = 1.03;

std::unique_ptr<Solver> make_backend(const std::string& name, const ClothModel& model) {
  if (name == "sdpa") return std::make_unique<SdpaSolver>(model);
  IpmOptions options;
  options.backend = name == "ipm_eigen"        ? CholeskyBackend::eigen
                    : name == "ipm_supernodal" ? CholeskyBackend::supernodal
                                               : CholeskyBackend::cholmod;
  if (name == "ipm_barrier") options.method = IpmMethod::barrier;
  return std::make_unique<IpmSolver>(model, options);
}

class SolverTest : public ::testing::TestWithParam<std::string> {};

TEST_P(SolverTest, SingleTriangleHeldAtOneVertexFoldsToTheAnalyticOptimum) {
  // Held at a, the cloth hangs flat in a vertical line: the depths (d_b, d_c) maximise d_b + d_c
  // over the ellipse ‖(d_b, d_c) Dm⁻¹‖ ≤ σ, whose optimum is d_k = σ e_k·m̂ with e_k the rest
  // edges from a and m̂ the unit direction of e_b + e_c (twice the median).
  garment::Mesh mesh;
  mesh.rest_m.resize(3, 3);
  mesh.rest_m << 0, 0.3, 0.1, 0, 0, 0.2, 0, 0, 0;
  mesh.triangles = {{0, 1, 2}};
  auto model = ClothModel::create(mesh, kSigma).value();
  auto solver = make_backend(GetParam(), model);
  const SimResult r = solver->solve({{0, {0.0, 0.0, 1.0}}});
  ASSERT_TRUE(r.optimal()) << r.message;
  const Eigen::Vector3d sum = mesh.rest_m.col(1) + mesh.rest_m.col(2);
  EXPECT_NEAR(r.objective_m, 3.0 - kSigma * sum.norm(), 1e-6);
  EXPECT_NEAR(r.positions_m(2, 1), 1.0 - kSigma * mesh.rest_m.col(1).dot(sum.normalized()), 1e-4);
  EXPECT_NEAR(r.positions_m(2, 2), 1.0 - kSigma * mesh.rest_m.col(2).dot(sum.normalized()), 1e-4);
  EXPECT_LE(r.max_strain, kSigma * (1 + 1e-6));
}

TEST_P(SolverTest, SingleGraspHangsOnTheVerticalLineBelowIt) {
  auto model = ClothModel::create(testing::two_sided_grid(0.6, 0.4, 6, 4), kSigma).value();
  auto solver = make_backend(GetParam(), model);
  for (int held : {0, 17}) {
    const Eigen::Vector3d grip(0.2, -0.1, 1.5);
    const SimResult r = solver->solve({{held, grip}});
    ASSERT_TRUE(r.optimal()) << r.message;
    for (int v = 0; v < model.vertex_count(); ++v) {
      EXPECT_NEAR(r.positions_m(0, v), grip.x(), 1e-3) << "vertex " << v << " held " << held;
      EXPECT_NEAR(r.positions_m(1, v), grip.y(), 1e-3) << "vertex " << v << " held " << held;
      EXPECT_LE(r.positions_m(2, v), grip.z() + 1e-9);
    }
    EXPECT_LE(r.max_strain, kSigma * (1 + 1e-6));
  }
}

TEST_P(SolverTest, GrippersFartherApartThanTheClothReachesAreInfeasible) {
  // A flat 0.6 m strip held by its two bottom corners: at most 0.6σ = 0.618 m apart.
  auto model = ClothModel::create(testing::flat_grid(0.6, 0.2, 6, 2), kSigma).value();
  auto solver = make_backend(GetParam(), model);
  const SimResult far = solver->solve({{0, {0, 0, 1}}, {6, {0.7, 0, 1}}});
  EXPECT_EQ(far.status, SolveStatus::infeasible) << far.message;
  const SimResult near = solver->solve({{0, {0, 0, 1}}, {6, {0.6, 0, 1}}});
  EXPECT_EQ(near.status, SolveStatus::optimal) << near.message;
  EXPECT_LE(near.max_strain, kSigma * (1 + 1e-6));
  // Held taut along the top, the strip hangs: every free vertex is below the grippers.
  for (int v = 7; v < model.vertex_count(); ++v) EXPECT_LT(near.positions_m(2, v), 1.0);
}

TEST_P(SolverTest, BadGraspsAreRejectedWithAReason) {
  auto model = ClothModel::create(testing::flat_grid(0.3, 0.2, 3, 2), kSigma).value();
  auto solver = make_backend(GetParam(), model);
  const SimResult out_of_range = solver->solve({{99, {0, 0, 1}}});
  EXPECT_EQ(out_of_range.status, SolveStatus::invalid_input);
  EXPECT_NE(out_of_range.message.find("99"), std::string::npos);
  const SimResult twice = solver->solve({{1, {0, 0, 1}}, {1, {0.1, 0, 1}}});
  EXPECT_EQ(twice.status, SolveStatus::invalid_input);
  EXPECT_EQ(solver->solve({}).status, SolveStatus::invalid_input);
}

INSTANTIATE_TEST_SUITE_P(Backends, SolverTest,
                         ::testing::Values("ipm_cholmod", "ipm_eigen", "ipm_supernodal",
                                           "ipm_barrier", "sdpa"));

TEST(ClothModel, RejectsBadMeshesAndSigma) {
  auto mesh = testing::flat_grid(0.3, 0.2, 3, 2);
  auto low_sigma = ClothModel::create(mesh, 0.99, "strip.obj");
  ASSERT_FALSE(low_sigma);
  EXPECT_NE(low_sigma.error().message.find("sigma"), std::string::npos);
  auto flat = mesh;
  flat.rest_m.col(flat.triangles[0][2]) =
      0.5 * (flat.rest_m.col(flat.triangles[0][0]) + flat.rest_m.col(flat.triangles[0][1]));
  auto degenerate = ClothModel::create(flat, kSigma, "strip.obj");
  ASSERT_FALSE(degenerate);
  EXPECT_NE(degenerate.error().message.find("zero area"), std::string::npos);
  auto fan = mesh;
  fan.rest_m.conservativeResize(3, fan.vertex_count() + 1);
  fan.rest_m.col(fan.vertex_count() - 1) << 0.05, 0.05, 0.1;
  fan.triangles.push_back({fan.triangles[0][0], fan.triangles[0][1], fan.vertex_count() - 1});
  fan.triangles.push_back({fan.triangles[0][1], fan.triangles[0][0], fan.vertex_count() - 1});
  auto non_manifold = ClothModel::create(fan, kSigma, "strip.obj");
  ASSERT_FALSE(non_manifold);
  EXPECT_NE(non_manifold.error().message.find("not manifold"), std::string::npos);
}

TEST(ClothModel, AnUngraspedPieceIsAnInputError) {
  auto a = testing::flat_grid(0.2, 0.2, 2, 2);
  auto b = testing::flat_grid(0.2, 0.2, 2, 2);
  garment::Mesh both;
  both.rest_m.resize(3, a.vertex_count() + b.vertex_count());
  both.rest_m << a.rest_m, (b.rest_m.colwise() + Eigen::Vector3d(1, 0, 0));
  both.triangles = a.triangles;
  for (auto t : b.triangles) {
    for (int& v : t) v += a.vertex_count();
    both.triangles.push_back(t);
  }
  auto model = ClothModel::create(both, kSigma).value();
  EXPECT_EQ(model.component_count(), 2);
  IpmSolver solver(model);
  const SimResult r = solver.solve({{0, {0, 0, 1}}});
  EXPECT_EQ(r.status, SolveStatus::invalid_input);
  EXPECT_NE(r.message.find("not grasped"), std::string::npos);
  EXPECT_TRUE(solver.solve({{0, {0, 0, 1}}, {a.vertex_count(), {1, 0, 1}}}).optimal());
}

// IPM against SDPA on seeded random one- and two-point grasps: objective and feasibility agree
// (positions need not: the optimum is not unique).
TEST(IpmVersusSdpa, RandomGraspsOnATwoSidedSheetAgree) {
  auto mesh = testing::two_sided_grid(0.5, 0.4, 7, 5);
  auto model = ClothModel::create(mesh, kSigma).value();
  IpmSolver ipm(model);
  SdpaSolver sdpa(model);
  std::mt19937 rng(20111);
  std::uniform_int_distribution<int> vertex(0, model.vertex_count() - 1);
  std::uniform_real_distribution<double> fraction(0.3, 1.0);
  for (int trial = 0; trial < 8; ++trial) {
    std::vector<GraspPoint> grasps{{vertex(rng), {0, 0, 1}}};
    if (trial % 2 == 1) {
      int other = vertex(rng);
      while (other == grasps[0].vertex) other = vertex(rng);
      const double rest = (mesh.rest_m.col(other) - mesh.rest_m.col(grasps[0].vertex)).norm();
      const double sep = fraction(rng) * std::max(rest, 0.05);
      grasps[0].position_m = {0, sep / 2, 1};
      grasps.push_back({other, {0, -sep / 2, 1}});
    }
    const SimResult a = ipm.solve(grasps);
    const SimResult b = sdpa.solve(grasps);
    ASSERT_EQ(a.status, b.status) << "trial " << trial << ": " << a.message << " / " << b.message;
    if (!a.optimal()) continue;
    EXPECT_LE(std::abs(a.objective_m - b.objective_m), 1e-6 * std::abs(b.objective_m))
        << "trial " << trial;
    EXPECT_LE(a.max_strain, kSigma * (1 + 1e-6));
    EXPECT_LE(b.max_strain, kSigma * (1 + 1e-6));
  }
}

}  // namespace
}  // namespace unfurl::sim
