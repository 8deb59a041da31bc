// Our interior-point solver for the §V problem (see solver.hpp for the problem).
//
// Default method (Phase II): a primal-dual interior-point method with Mehrotra's predictor-
// corrector on the KKT conditions of min Σz s.t. G_e(x) = σ²I₂ − F_eᵀF_e ⪰ 0, with a 2×2 dual
// Λ_e per triangle and the HKM-type symmetrisation of Λ_e G_e = μI. (G_e ⪰ 0 is the paper's
// 5×5 LMI [[σ²I₃, F_e],[F_eᵀ, I₂]] ⪰ 0 by a Schur complement; working with the 2×2 form keeps
// every per-triangle operation 2×2.) The x-system has the pattern of the barrier Hessian, so one
// symbolic analysis per mesh serves every solve (every vertex stays in the pattern; grasped
// vertices get identity rows). Its duality gap is Σ⟨Λ_e, G_e⟩ once stationarity holds.
//
// Fallback and option (IpmMethod::barrier): a long-step primal log-barrier method on
// −log det(σ²I₂ − F_eᵀF_e), the 5×5 LMI barrier up to a constant. Each step factors the Hessian
// once and solves for H⁻¹c and H⁻¹∇φ, from which the Newton decrement at any t is a quadratic
// in t; once the iterate is centred t grows by a fixed factor and the same factorisation gives
// the step. Slower (~50 steps against ~20) but monotone; a stalled primal-dual run falls back
// to it.
//
// Phase I: when the grasps do not admit an obviously strictly feasible start, the same barrier
// with a free bound s (minimise s subject to σ_max(F_e) ≤ s, the 5×5 LMI with s on its diagonal)
// finds one, or certifies by its duality gap that min s > σ: the grasp is `infeasible`.
//
// Contract: bound to one ClothModel (which must outlive it); the factorisation pattern is built
// in the constructor. Not thread-safe; one solver per thread.
//
// Example usage:
//   auto model = ClothModel::create(mesh, 1.03).value();
//   IpmSolver solver(model);
//   SimResult r = solver.solve({{left, {0, 0.25, 1.0}}, {right, {0, -0.25, 1.0}}});
//   if (r.optimal()) use(r.positions_m);
#pragma once

#include <memory>
#include <vector>

#include "unfurl/sim/solver.hpp"
#include "unfurl/sim/sparse_cholesky.hpp"

namespace unfurl::sim {

enum class IpmMethod {
  primal_dual,  // Mehrotra predictor-corrector on the 2×2 complementarity (default)
  barrier,      // long-step primal log-barrier path following
};

struct IpmOptions {
  IpmMethod method = IpmMethod::primal_dual;
  // Stop when the duality gap (bound) is at most relative_gap · (1 + |Σz|) and, for the
  // primal-dual method, the stationarity residual ‖c + Σ∇⟨Λ, FᵀF⟩‖∞ is at most dual_residual
  // (c has unit entries: one per free vertex height).
  double relative_gap = 1e-9;
  double dual_residual = 1e-6;
  // If the end game stalls, the best iterate with a small gap is accepted when its residual is
  // at most this.
  double dual_residual_fallback = 1e-5;
  int max_newton_steps = 400;
  // Long steps: once the Newton decrement is at most `centred`, t grows by `growth` (both
  // phases), reusing the factorisation for the step towards the new central point.
  double centred = 2.0;
  double growth = 10;
  // Primal-dual: eigenvalues of G^½ΛG^½ are kept within [μ/κ, κμ], κ = neighbourhood.
  double neighbourhood = 1e3;
  // supernodal: 3-5x faster than CHOLMOD simplicial per factorize+solve (bench/cholesky_bench).
  CholeskyBackend backend = CholeskyBackend::supernodal;
};

class IpmSolver final : public Solver {
 public:
  explicit IpmSolver(const ClothModel& model, IpmOptions options = {});
  ~IpmSolver() override;
  IpmSolver(const IpmSolver&) = delete;
  IpmSolver& operator=(const IpmSolver&) = delete;

  SimResult solve(const std::vector<GraspPoint>& grasps) override;
  const char* name() const override { return "ipm"; }
  const IpmOptions& options() const { return options_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  IpmOptions options_;
};

}  // namespace unfurl::sim
