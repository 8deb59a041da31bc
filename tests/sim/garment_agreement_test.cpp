// IPM against SDPA on the shipped test garments (meshed at the paper's ~300 triangles): seeded
// random one- and two-point grasps, objective and feasibility must agree.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/geodesic.hpp"
#include "unfurl/sim/ipm_solver.hpp"
#include "unfurl/sim/sdpa_solver.hpp"

namespace unfurl::sim {
namespace {

constexpr double kSigma = 1.03;

std::string source_dir() {
  const char* dir = std::getenv("UNFURL_SOURCE_DIR");
  return dir ? dir : ".";
}

TEST(IpmVersusSdpa, EveryTestGarmentAgrees) {
  auto specs = garment::load_garment_dir(source_dir() + "/garments/test");
  ASSERT_TRUE(specs) << specs.error().message;
  ASSERT_GE(specs->size(), 7u);
  std::mt19937 rng(2011);
  for (const auto& spec : *specs) {
    auto garment = garment::build_garment_mesh_near(spec, 300);
    ASSERT_TRUE(garment) << garment.error().message;
    auto model = ClothModel::create(garment->mesh, kSigma, spec.id).value();
    IpmSolver ipm(model);
    SdpaSolver sdpa(model);
    std::uniform_int_distribution<int> vertex(0, model.vertex_count() - 1);
    std::uniform_real_distribution<double> fraction(0.2, 0.95);
    for (int trial = 0; trial < 7; ++trial) {
      const int held = vertex(rng);
      std::vector<GraspPoint> grasps{{held, {0, 0, 0}}};
      if (trial >= 2) {
        int other = vertex(rng);
        while (other == held) other = vertex(rng);
        const double geodesic =
            garment::geodesic_distances_from(garment->mesh, held).value()[other];
        // The last trial is beyond reach: farther apart than σ times the surface distance.
        const double sep = (trial == 6 ? 1.2 : fraction(rng)) * kSigma * geodesic;
        grasps = {{held, {0, sep / 2, 0}}, {other, {0, -sep / 2, 0}}};
      }
      const SimResult a = ipm.solve(grasps);
      const SimResult b = sdpa.solve(grasps);
      SCOPED_TRACE(spec.id + " trial " + std::to_string(trial) + ": " + a.message + " / " +
                   b.message);
      ASSERT_EQ(a.status, b.status);
      if (trial == 6) {
        EXPECT_EQ(a.status, SolveStatus::infeasible);
      }
      if (!a.optimal()) continue;
      EXPECT_LE(std::abs(a.objective_m - b.objective_m), 1e-6 * std::abs(b.objective_m));
      EXPECT_LE(a.max_strain, kSigma * (1 + 1e-6));
      EXPECT_LE(b.max_strain, kSigma * (1 + 1e-6));
    }
  }
}

}  // namespace
}  // namespace unfurl::sim
