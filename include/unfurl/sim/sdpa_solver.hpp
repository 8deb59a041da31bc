// The reference backend: the paper's own formulation of §V handed to SDPA 7.3 — one 5×5 SDP block
// [[σ²I₃, F_e],[F_eᵀ, I₂]] ⪰ 0 per triangle, the free vertex coordinates as SDPA's x.
//
// SDPA is run with one thread (it otherwise starts a thread per block per iteration and
// collapses when the other core is busy; see ../shared/MEASURED.md) and its output silenced.
// Slow (≈ 0.2–0.5 s per 300-triangle problem): for tests and benchmarks, never the daemon.
#pragma once

#include "unfurl/sim/solver.hpp"

namespace unfurl::sim {

struct SdpaOptions {
  double epsilon = 1e-7;  // SDPA's epsilonStar and epsilonDash (its default)
  int max_iterations = 200;
};

class SdpaSolver final : public Solver {
 public:
  explicit SdpaSolver(const ClothModel& model, SdpaOptions options = {});
  SimResult solve(const std::vector<GraspPoint>& grasps) override;
  const char* name() const override { return "sdpa"; }

 private:
  const ClothModel& model_;
  SdpaOptions options_;
};

}  // namespace unfurl::sim
