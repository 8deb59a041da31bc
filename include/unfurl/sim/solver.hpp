// The convex strain-limiting simulation of §V: minimise Σ_i z_i (gravitational potential)
// subject to the grasped vertices fixed at the grippers and σ_max(F_e) ≤ σ for every triangle.
//
// Two backends solve the identical problem: our interior-point method (ipm_solver.hpp) and SDPA
// (sdpa_solver.hpp), the reference. The optimal energy is unique, the optimal positions are not
// (a one-point hang may swing sideways at no cost). What callers may rely on: when all grippers
// lie on one vertical line (one grasp) the optimal positions lie exactly on it; when they lie in
// one vertical plane (two grasps) the positions lie in that plane — the symmetric optimum, which
// is what a central-path method returns and what SDPA returns too.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "unfurl/sim/cloth_model.hpp"

namespace unfurl::sim {

enum class SolveStatus {
  optimal,            // converged to the requested relative gap, strain within σ
  infeasible,         // no configuration satisfies the grasps (grippers too far apart)
  iteration_limit,    // stopped before convergence; positions are the last strictly feasible ones
  numerical_failure,  // factorisation or line search broke down; positions are not meaningful
  invalid_input,      // the grasps were rejected before solving (see message)
};
std::string to_string(SolveStatus status);

struct SimResult {
  SolveStatus status = SolveStatus::numerical_failure;
  std::string message;
  Eigen::Matrix3Xd positions_m;  // one column per vertex
  double objective_m = 0;        // Σ_i z_i over all vertices
  double max_strain = 0;         // max_e σ_max(F_e)
  int iterations = 0;            // Newton steps (IPM) or solver iterations (SDPA), all phases
  double solve_ms = 0;

  bool optimal() const { return status == SolveStatus::optimal; }
};

// A solver bound to one ClothModel (which must outlive it). Not thread-safe: use one per thread
// (the pool gives each worker its own).
class Solver {
 public:
  virtual ~Solver() = default;
  virtual SimResult solve(const std::vector<GraspPoint>& grasps) = 0;
  virtual const char* name() const = 0;
};

}  // namespace unfurl::sim
