#include "unfurl/sim/sdpa_solver.hpp"

#include <sdpa_call.h>

#include <chrono>
#include <map>

#include "unfurl/core/strings.hpp"

namespace unfurl::sim {

SdpaSolver::SdpaSolver(const ClothModel& model, SdpaOptions options)
    : model_(model), options_(options) {}

SimResult SdpaSolver::solve(const std::vector<GraspPoint>& grasps) {
  const auto start = std::chrono::steady_clock::now();
  SimResult result;
  if (auto status = model_.check_grasps(grasps); !status) {
    result.status = SolveStatus::invalid_input;
    result.message = status.error().message;
    return result;
  }
  const int vertices = model_.vertex_count();
  std::vector<int> pinned_at(vertices, -1);
  for (size_t k = 0; k < grasps.size(); ++k) pinned_at[grasps[k].vertex] = static_cast<int>(k);
  // SDPA's x: the free coordinates, 1-based.
  std::vector<int> variable(3 * vertices, 0);
  int free_count = 0;
  for (int v = 0; v < vertices; ++v) {
    if (pinned_at[v] >= 0) continue;
    for (int r = 0; r < 3; ++r) variable[3 * v + r] = ++free_count;
  }
  const double sigma = model_.sigma();

  SDPA sdpa;
  sdpa.setDisplay(nullptr);
  sdpa.setResultFile(nullptr);
  sdpa.setParameterType(SDPA::PARAMETER_DEFAULT);
  sdpa.setParameterEpsilonStar(options_.epsilon);
  sdpa.setParameterEpsilonDash(options_.epsilon);
  sdpa.setParameterMaxIteration(options_.max_iterations);
  sdpa.setNumThreads(1);
  sdpa.inputConstraintNumber(free_count);
  sdpa.inputBlockNumber(model_.triangle_count());
  for (int e = 0; e < model_.triangle_count(); ++e) {
    sdpa.inputBlockSize(e + 1, 5);
    sdpa.inputBlockType(e + 1, SDPA::SDP);
  }
  sdpa.initializeUpperTriangleSpace();
  for (int v = 0; v < vertices; ++v) {
    if (pinned_at[v] < 0) sdpa.inputCVec(variable[3 * v + 2], 1.0);
  }
  // X = Σ_k F_k x_k − F_0 = [[σ²I₃, F_e],[F_eᵀ, I₂]]; F_0 carries the constant part (the
  // identity blocks and the grasped vertices' contribution to F_e), negated.
  for (int e = 0; e < model_.triangle_count(); ++e) {
    const int block = e + 1;
    for (int i = 1; i <= 3; ++i) sdpa.inputElement(0, block, i, i, -sigma * sigma);
    for (int i = 4; i <= 5; ++i) sdpa.inputElement(0, block, i, i, -1.0);
    const auto& t = model_.triangles()[e];
    const auto& g = model_.shape_gradients()[e];
    Eigen::Matrix<double, 3, 2> constant = Eigen::Matrix<double, 3, 2>::Zero();
    for (int a = 0; a < 3; ++a) {
      const int v = t[a];
      if (pinned_at[v] >= 0) {
        constant += grasps[pinned_at[v]].position_m * g.row(a);
        continue;
      }
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 2; ++c) {
          if (g(a, c) != 0.0) sdpa.inputElement(variable[3 * v + r], block, r + 1, 4 + c, g(a, c));
        }
      }
    }
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 2; ++c) {
        if (constant(r, c) != 0.0) sdpa.inputElement(0, block, r + 1, 4 + c, -constant(r, c));
      }
    }
  }
  sdpa.initializeUpperTriangle();
  sdpa.initializeSolve();
  sdpa.solve();

  const double* x = sdpa.getResultXVec();
  result.positions_m.resize(3, vertices);
  for (int v = 0; v < vertices; ++v) {
    for (int r = 0; r < 3; ++r) {
      result.positions_m(r, v) =
          pinned_at[v] >= 0 ? grasps[pinned_at[v]].position_m[r] : x[variable[3 * v + r] - 1];
    }
  }
  result.objective_m = result.positions_m.row(2).sum();
  result.max_strain = model_.max_strain(result.positions_m);
  result.iterations = sdpa.getIteration();
  char phase[64] = {0};
  sdpa.getPhaseString(phase);
  // Translate SDPA's phase at this boundary. SDPA's "primal" is our problem (x and X = S(x));
  // dUNBD / pINF_dFEAS mean the grasp admits no admissible configuration.
  const std::string phase_name(trim(phase));
  if (phase_name == "pdOPT") {
    result.status = SolveStatus::optimal;
  } else if (phase_name == "pINF_dFEAS" || phase_name == "dUNBD" || phase_name == "pdINF") {
    result.status = SolveStatus::infeasible;
  } else if (result.iterations >= options_.max_iterations) {
    result.status = SolveStatus::iteration_limit;
  } else {
    result.status = SolveStatus::numerical_failure;  // pFEAS, dFEAS, pdFEAS, noINFO, pUNBD
  }
  result.message =
      cat("SDPA phase ", phase, ", primal ", sdpa.getPrimalObj(), ", dual ", sdpa.getDualObj());
  sdpa.terminate();
  result.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace unfurl::sim
