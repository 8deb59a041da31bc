#include "unfurl/sim/ipm_solver.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "triangle_barrier.hpp"
#include "unfurl/core/log.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::sim {
namespace {

constexpr double kBarrierParameterPhase2 = 4.0;  // per triangle, see ipm_solver.hpp
constexpr double kBarrierParameterPhase1 = 5.0;  // the 5×5 LMI with s on its diagonal

double elapsed_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// λ(t) = √((tc + g)ᵀH⁻¹(tc + g)) from c_u = cᵀH⁻¹c, c_w = cᵀH⁻¹g, g_w = gᵀH⁻¹g: one
// factorisation gives the decrement for every t.
double newton_decrement(double t, double c_u, double c_w, double g_w) {
  return std::sqrt(std::max(0.0, t * t * c_u + 2 * t * c_w + g_w));
}

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& v) {
  const Eigen::Vector3d trial =
      std::abs(v.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return v.cross(trial).normalized();
}

}  // namespace

struct IpmSolver::Impl {
  const ClothModel& model;
  int n = 0;  // 3 × vertices
  // Upper triangle of the Newton matrix in CSC form; the pattern is the union of the 9×9
  // triangle blocks and never changes.
  std::vector<int> col_start, row_index;
  std::vector<double> values;
  // Per triangle, the value index of each entry of its 9×9 block's upper half (p ≤ q, row by
  // row): the global entry (min, max) of the pair, 45 per triangle (kTriangleUpperEntries).
  std::vector<int> upper_slot;
  // Per vertex, the value indices in its three rows and columns, cleared for a grasped vertex.
  std::vector<std::vector<int>> slots_of_vertex;
  std::vector<int> diagonal;
  std::unique_ptr<SparseCholesky> cholesky;
  std::vector<char> pinned;  // per vertex

  // Scratch, sized once.
  Eigen::VectorXd gradient, h_xs, u, w, w_scratch, step_x, trial_x;

  explicit Impl(const ClothModel& m, CholeskyBackend backend) : model(m) {
    n = 3 * model.vertex_count();
    std::vector<std::vector<int>> rows_of_col(n);
    for (const auto& t : model.triangles()) {
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          for (int r = 0; r < 3; ++r) {
            for (int s = 0; s < 3; ++s) {
              const int gi = 3 * t[a] + r, gj = 3 * t[b] + s;
              if (gi <= gj) rows_of_col[gj].push_back(gi);
            }
          }
        }
      }
    }
    col_start.assign(n + 1, 0);
    for (int j = 0; j < n; ++j) {
      auto& rows = rows_of_col[j];
      std::sort(rows.begin(), rows.end());
      rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
      col_start[j + 1] = col_start[j] + static_cast<int>(rows.size());
      row_index.insert(row_index.end(), rows.begin(), rows.end());
    }
    values.assign(row_index.size(), 0.0);
    auto index_of = [&](int gi, int gj) {
      const auto first = row_index.begin() + col_start[gj];
      const auto last = row_index.begin() + col_start[gj + 1];
      return static_cast<int>(std::lower_bound(first, last, gi) - row_index.begin());
    };
    diagonal.resize(n);
    for (int j = 0; j < n; ++j) diagonal[j] = index_of(j, j);
    upper_slot.reserve(kTriangleUpperEntries * model.triangle_count());
    for (int e = 0; e < model.triangle_count(); ++e) {
      const auto& t = model.triangles()[e];
      for (int p = 0; p < 9; ++p) {
        for (int q = p; q < 9; ++q) {
          const int gi = 3 * t[p / 3] + p % 3, gj = 3 * t[q / 3] + q % 3;
          upper_slot.push_back(index_of(std::min(gi, gj), std::max(gi, gj)));
        }
      }
    }
    slots_of_vertex.resize(model.vertex_count());
    for (int j = 0; j < n; ++j) {
      for (int k = col_start[j]; k < col_start[j + 1]; ++k) {
        slots_of_vertex[j / 3].push_back(k);
        if (row_index[k] / 3 != j / 3) slots_of_vertex[row_index[k] / 3].push_back(k);
      }
    }
    cholesky = make_sparse_cholesky(backend);
    cholesky->analyze(n, col_start.data(), row_index.data());
    pinned.assign(model.vertex_count(), 0);
    for (auto* v : {&gradient, &h_xs, &u, &w, &w_scratch, &step_x, &trial_x}) v->setZero(n);
  }

  // Σ_e barrier at (x, bound); false when some triangle is not strictly inside. Phase I
  // (`free_bound`) adds −log s per triangle (the 5×5 LMI barrier with s on its diagonal).
  bool barrier_value(const Eigen::VectorXd& x, double bound, bool free_bound, double& value) const {
    value = 0;
    for (int e = 0; e < model.triangle_count(); ++e) {
      double term;
      if (!triangle_barrier_value(gradient_of(x, e), bound, term)) return false;
      value += term;
    }
    if (free_bound) value -= model.triangle_count() * std::log(bound);
    return true;
  }

  Eigen::Map<const Eigen::Matrix3Xd> positions_of(const Eigen::VectorXd& x) const {
    return {x.data(), 3, model.vertex_count()};
  }
  double objective_of(const Eigen::VectorXd& x) const { return positions_of(x).row(2).sum(); }

  Eigen::Matrix<double, 3, 2> gradient_of(const Eigen::VectorXd& x, int e) const {
    const auto& t = model.triangles()[e];
    const auto& g = model.shape_gradients()[e];
    Eigen::Matrix<double, 3, 2> f;
    f.noalias() = x.segment<3>(3 * t[0]) * g.row(0);
    f.noalias() += x.segment<3>(3 * t[1]) * g.row(1);
    f.noalias() += x.segment<3>(3 * t[2]) * g.row(2);
    return f;
  }

  // Gradient into `gradient`, Hessian values into `values` (pinned rows → identity). With
  // `free_bound`, also ∂/∂s (grad_s), ∂²/∂s∂x (h_xs) and ∂²/∂s² (h_ss).
  bool assemble(const Eigen::VectorXd& x, double bound, bool free_bound, double& grad_s,
                double& h_ss) {
    std::fill(values.begin(), values.end(), 0.0);
    gradient.setZero();
    if (free_bound) h_xs.setZero();
    grad_s = 0;
    h_ss = 0;
    TriangleDerivatives d;
    for (int e = 0; e < model.triangle_count(); ++e) {
      const auto& t = model.triangles()[e];
      if (!triangle_barrier_derivatives(gradient_of(x, e), model.shape_gradients()[e], bound,
                                        free_bound, d)) {
        return false;
      }
      for (int p = 0; p < 9; ++p) {
        const int vp = t[p / 3];
        if (pinned[vp]) continue;
        gradient[3 * vp + p % 3] += d.gradient[p];
        if (free_bound) h_xs[3 * vp + p % 3] += d.cross_bound[p];
      }
      scatter_upper(e, d.hessian);
      grad_s += d.gradient_bound;
      h_ss += d.hessian_bound;
    }
    if (free_bound) {
      const double m = model.triangle_count();
      grad_s -= m / bound;
      h_ss += m / (bound * bound);
    }
    set_pinned_identity();
    return true;
  }

  // Late in the path the Newton matrix mixes curvatures 1e12 apart (active triangles against
  // free swinging directions) and Cholesky can lose positive definiteness to rounding; a small
  // diagonal shift then gives a slightly damped Newton step instead of a failure.
  bool factor() {
    FactorStatus status = cholesky->factorize(values.data());
    if (status != FactorStatus::not_positive_definite) return status == FactorStatus::ok;
    double largest = 0;
    for (int j = 0; j < n; ++j) largest = std::max(largest, values[diagonal[j]]);
    for (double shift = 1e-14 * largest; shift < 1e-6 * largest; shift *= 100) {
      for (int j = 0; j < n; ++j) values[diagonal[j]] += shift;
      status = cholesky->factorize(values.data());
      if (status != FactorStatus::not_positive_definite) return status == FactorStatus::ok;
    }
    return false;
  }

  // Adds the upper half of a triangle's 9×9 block into `values`; set_pinned_identity then
  // removes what landed in grasped vertices' rows and columns (branch-free inner loop).
  void scatter_upper(int e, const TriangleUpper& upper) {
    const int* slot = &upper_slot[kTriangleUpperEntries * e];
    for (int k = 0; k < kTriangleUpperEntries; ++k) values[slot[k]] += upper[k];
  }
  void set_pinned_identity() {
    for (int v = 0; v < model.vertex_count(); ++v) {
      if (!pinned[v]) continue;
      for (int k : slots_of_vertex[v]) values[k] = 0.0;
      for (int r = 0; r < 3; ++r) values[diagonal[3 * v + r]] = 1.0;
    }
  }
  // Adds 2·J_eᵀ vec(F_e P) (the x-gradient of ⟨P, F_eᵀF_e⟩) into `out`, skipping grasped vertices.
  void add_gram_gradient(int e, const Eigen::Matrix<double, 3, 2>& f, const Eigen::Matrix2d& p,
                         Eigen::VectorXd& out) const {
    const auto& t = model.triangles()[e];
    const Eigen::Matrix3d block = 2 * model.shape_gradients()[e] * (f * p).transpose();
    for (int a = 0; a < 3; ++a) {
      if (pinned[t[a]]) continue;
      out.segment<3>(3 * t[a]) += block.row(a).transpose();
    }
  }

  enum class PrimalDualOutcome { converged, stalled, failed };
  PrimalDualOutcome primal_dual(Eigen::VectorXd& x, const Eigen::VectorXd& cost,
                                const IpmOptions& options, int& steps, bool trace,
                                std::string& message);

  Eigen::VectorXd initial_positions(const std::vector<GraspPoint>& grasps) const;

  SimResult run(const std::vector<GraspPoint>& grasps, const IpmOptions& options);
};

Eigen::VectorXd IpmSolver::Impl::initial_positions(const std::vector<GraspPoint>& grasps) const {
  // A similarity transform of the flat rest shape that puts the grasped vertices at (or near)
  // the grippers with the cloth hanging below them; strain is then the scale, so for reachable
  // grasps this start is strictly feasible and Phase I is skipped.
  const Eigen::Matrix3Xd& rest = model.rest_m();
  const Eigen::Vector3d centroid = rest.rowwise().mean();
  const Eigen::Matrix3Xd centred = rest.colwise() - centroid;
  Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred, Eigen::ComputeFullU);
  const Eigen::Vector3d normal = svd.matrixU().col(2);
  const double scale_cap = 0.95;  // strain of the start when nothing forces more
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();

  Eigen::Matrix3d rotation;
  Eigen::Vector3d anchor_rest, anchor_world;
  double scale = scale_cap;
  const GraspPoint& first = grasps.front();
  anchor_rest = rest.col(first.vertex);
  anchor_world = first.position_m;
  int second = -1;
  for (size_t k = 1; k < grasps.size(); ++k) {
    if ((rest.col(grasps[k].vertex) - anchor_rest).norm() > 1e-9) {
      second = static_cast<int>(k);
      break;
    }
  }
  if (second < 0 || (grasps[second].position_m - anchor_world).norm() < 1e-12) {
    // Hang the sheet vertically below the first grasp, towards its centroid.
    Eigen::Vector3d in_plane = centroid - anchor_rest;
    in_plane -= in_plane.dot(normal) * normal;
    const Eigen::Vector3d a_rest =
        in_plane.norm() > 1e-12 ? in_plane.normalized() : any_perpendicular(normal);
    const Eigen::Vector3d h_rest = normal.cross(a_rest);
    const Eigen::Vector3d a_world = down;
    const Eigen::Vector3d h_world = Eigen::Vector3d::UnitX();
    Eigen::Matrix3d from, to;
    from << a_rest, h_rest, normal;
    to << a_world, h_world, a_world.cross(h_world);
    rotation = to * from.transpose();
  } else {
    // Map the first two grasped vertices' segment exactly, the rest of the sheet below it.
    const Eigen::Vector3d seg_rest = rest.col(grasps[second].vertex) - anchor_rest;
    const Eigen::Vector3d seg_world = grasps[second].position_m - anchor_world;
    scale = seg_world.norm() / seg_rest.norm();
    Eigen::Vector3d a_rest = seg_rest.normalized();
    a_rest -= a_rest.dot(normal) * normal;
    a_rest.normalize();
    Eigen::Vector3d h_rest = normal.cross(a_rest);
    if ((centroid - anchor_rest).dot(h_rest) < 0) h_rest = -h_rest;
    const Eigen::Vector3d n_rest = a_rest.cross(h_rest);
    const Eigen::Vector3d a_world = seg_world.normalized();
    Eigen::Vector3d h_world = down - down.dot(a_world) * a_world;
    h_world = h_world.norm() > 1e-9 ? h_world.normalized() : any_perpendicular(a_world);
    Eigen::Matrix3d from, to;
    from << a_rest, h_rest, n_rest;
    to << a_world, h_world, a_world.cross(h_world);
    rotation = to * from.transpose();
  }
  Eigen::VectorXd x(n);
  for (int v = 0; v < model.vertex_count(); ++v) {
    x.segment<3>(3 * v) = anchor_world + scale * rotation * (rest.col(v) - anchor_rest);
  }
  for (const auto& g : grasps) x.segment<3>(3 * g.vertex) = g.position_m;
  return x;
}

namespace {

// Largest α ≤ cap with Λ + αΔΛ ≻ 0 (2×2): the first positive root of the quadratic det.
double dual_step_limit(const Eigen::Matrix2d& l, const Eigen::Matrix2d& d, double cap) {
  const double a = l.determinant();
  const double b = l(0, 0) * d(1, 1) + l(1, 1) * d(0, 0) - 2 * l(0, 1) * d(0, 1);
  const double c = d.determinant();
  double limit = cap;
  auto consider = [&](double root) {
    if (root > 0 && root < limit) limit = root;
  };
  if (std::abs(c) < 1e-300) {
    if (b < 0) consider(-a / b);
  } else {
    const double disc = b * b - 4 * a * c;
    if (disc >= 0) {
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      consider(q / c);
      if (q != 0) consider(a / q);
    }
  }
  return limit;
}

// Largest α ≤ cap with σ_max(F + αD) < σ; ‖F + αD‖ is convex in α, so the admissible α form an
// interval containing 0 and bisection finds its end; to 1e-6 of `cap`, since the step taken is
// 0.99 of the smallest limit anyway.
double primal_step_limit(const Eigen::Matrix<double, 3, 2>& f, const Eigen::Matrix<double, 3, 2>& d,
                         double sigma, double cap) {
  if (strictly_inside(f + cap * d, sigma)) return cap;
  double lo = 0, hi = cap;
  for (int k = 0; k < 50 && hi - lo > 1e-6 * cap; ++k) {
    const double mid = 0.5 * (lo + hi);
    (strictly_inside(f + mid * d, sigma) ? lo : hi) = mid;
  }
  return lo;
}

Eigen::Matrix2d symmetric_part(const Eigen::Matrix2d& m) {
  return 0.5 * (m + m.transpose());
}

// G = σ²I − FᵀF, the 2×2 constraint matrix of one triangle.
Eigen::Matrix2d strain_gram_matrix(const Eigen::Matrix<double, 3, 2>& f, double sigma) {
  return sigma * sigma * Eigen::Matrix2d::Identity() - f.transpose() * f;
}

// ⟨Λ, G⟩: one triangle's share of the duality gap.
double pair_product(const Eigen::Matrix2d& lambda, const Eigen::Matrix2d& gram) {
  return (lambda.array() * gram.array()).sum();
}

// Keeps Λ in a neighbourhood of the central path: the eigenvalues of G^½ Λ G^½ (all equal to μ
// on the path) are clipped to [μ/κ, κμ] — the matrix form of IPOPT's κ_Σ safeguard. Without it
// a few triangles' duals run to their boundary and the dual steps stall.
Eigen::Matrix2d clip_to_neighbourhood(const Eigen::Matrix2d& lambda, const Eigen::Matrix2d& gram,
                                      double mu, double kappa) {
  // G^½ Λ G^½ is similar to ΛG, whose 2×2 trace and determinant give the eigenvalues directly;
  // the factorisation is needed only for the (rare) triangles outside the neighbourhood.
  const double lo = mu / kappa, hi = mu * kappa;
  const Eigen::Matrix2d product = lambda * gram;
  const double half_trace = 0.5 * product.trace();
  const double radius =
      std::sqrt(std::max(0.0, half_trace * half_trace - lambda.determinant() * gram.determinant()));
  if (half_trace - radius >= lo && half_trace + radius <= hi) return lambda;
  const Eigen::LLT<Eigen::Matrix2d> llt(gram);
  const Eigen::Matrix2d l = llt.matrixL();
  const Eigen::Matrix2d scaled = l.transpose() * lambda * l;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(scaled);
  const Eigen::Vector2d clipped = eigen.eigenvalues().cwiseMax(lo).cwiseMin(hi);
  const Eigen::Matrix2d m =
      eigen.eigenvectors() * clipped.asDiagonal() * eigen.eigenvectors().transpose();
  const Eigen::Matrix2d l_inv = l.inverse();
  return l_inv.transpose() * m * l_inv;
}

}  // namespace

// Mehrotra predictor-corrector on the KKT conditions of min cᵀx s.t. G_e(x) = σ²I − F_eᵀF_e ⪰ 0
// with 2×2 duals Λ_e: stationarity c + Σ_e ∇⟨Λ_e, F_eᵀF_e⟩ = 0 and Λ_e G_e = μI, linearised
// with the HKM-type symmetrisation ΔΛ = μW − Λ − sym(Λ ΔG W). The x-system has the barrier
// Hessian's pattern (triangle_primal_dual_hessian), so it reuses the symbolic factorisation;
// the duality gap is exactly Σ⟨Λ_e, G_e⟩ once stationarity holds (L is convex in x).
IpmSolver::Impl::PrimalDualOutcome IpmSolver::Impl::primal_dual(Eigen::VectorXd& x,
                                                                const Eigen::VectorXd& cost,
                                                                const IpmOptions& options,
                                                                int& steps, bool trace,
                                                                std::string& message) {
  const int m = model.triangle_count();
  const double sigma = model.sigma();
  // The primal-dual Newton matrices stay far better conditioned than the barrier's late ones
  // (the duals carry the scaling), so plain substitution is accurate enough here.
  struct RefinementOff {
    SparseCholesky& cholesky;
    explicit RefinementOff(SparseCholesky& c) : cholesky(c) { cholesky.set_refinement(false); }
    ~RefinementOff() { cholesky.set_refinement(true); }
  } refinement_off(*cholesky);
  std::vector<Eigen::Matrix<double, 3, 2>> f(m), df(m);
  // dlambda holds the predictor's ΔΛ, then the corrector's.
  std::vector<Eigen::Matrix2d> gram(m), w(m), lambda(m), dlambda(m), dg_aff(m), correction(m);
  Eigen::VectorXd residual(n), rhs(n), dx_aff(n);
  auto update_primal = [&]() -> bool {
    for (int e = 0; e < m; ++e) {
      f[e] = gradient_of(x, e);
      if (!strain_gram_inverse(f[e], sigma, w[e])) return false;
      gram[e] = strain_gram_matrix(f[e], sigma);
    }
    return true;
  };
  auto gram_change = [&](int e, const Eigen::Matrix<double, 3, 2>& d) -> Eigen::Matrix2d {
    return -(d.transpose() * f[e] + f[e].transpose() * d);  // ΔG, linear part
  };
  if (!update_primal()) {
    message = "primal-dual start is not strictly feasible";
    return PrimalDualOutcome::failed;
  }
  // Initial duals on the central path of the barrier at the start: Λ = μ₀W with the μ₀ that
  // best fits stationarity (least squares in the Newton metric). With Λ = W/t₀ the first
  // primal-dual Newton matrix is the barrier Hessian over t₀, so its factorisation serves the
  // first iteration too (solves scaled by t₀).
  double t0 = 1;
  {
    double unused_s, unused_ss;
    if (!assemble(x, sigma, false, unused_s, unused_ss) || !factor()) {
      message = "Newton matrix at the start is not positive definite";
      return PrimalDualOutcome::failed;
    }
    ++steps;
    u = cost;
    cholesky->solve(u);
    w_scratch = gradient;
    cholesky->solve(w_scratch);
    t0 = std::max(1e-6, -cost.dot(w_scratch) / cost.dot(u));
    for (int e = 0; e < m; ++e) lambda[e] = w[e] / t0;
  }
  // The best iterate whose gap is small, for when the end game stalls on the last digits of
  // stationarity (rounding in the near-singular Newton matrix).
  double best_residual = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_x;
  std::string best_message;
  auto best_or = [&](PrimalDualOutcome outcome, std::string why) {
    if (best_residual <= options.dual_residual_fallback) {
      x = best_x;
      message = best_message;
      return PrimalDualOutcome::converged;
    }
    message = std::move(why);
    return outcome;
  };
  for (int iteration = 0; steps < options.max_newton_steps; ++iteration) {
    // Gap, residual, convergence.
    double gap = 0;
    residual = cost;
    Eigen::VectorXd& barrier_gradient = w_scratch;
    barrier_gradient.setZero();
    for (int e = 0; e < m; ++e) {
      gap += pair_product(lambda[e], gram[e]);
      add_gram_gradient(e, f[e], lambda[e], residual);
      add_gram_gradient(e, f[e], w[e], barrier_gradient);
    }
    const double objective = objective_of(x);
    const double residual_norm = residual.lpNorm<Eigen::Infinity>();
    if (trace) {
      log::debug(cat("ipm PD step ", steps, " gap ", gap, " residual ", residual_norm, " obj ",
                     objective));
    }
    const double gap_target = options.relative_gap * (1.0 + std::abs(objective));
    if (gap <= gap_target && residual_norm <= options.dual_residual) {
      message = cat("optimal: duality gap ", gap, " m, dual residual ", residual_norm);
      return PrimalDualOutcome::converged;
    }
    if (gap <= gap_target && residual_norm < best_residual) {
      best_residual = residual_norm;
      best_x = x;
      best_message = cat("optimal: duality gap ", gap, " m, dual residual ", residual_norm);
    }
    const double mu = gap / (2.0 * m);
    // Newton matrix M, applied as M⁻¹v = solve_scale · (factorised matrix)⁻¹v.
    double solve_scale = 1.0;
    if (iteration == 0) {
      solve_scale = t0;
    } else {
      std::fill(values.begin(), values.end(), 0.0);
      TriangleUpper block;
      for (int e = 0; e < m; ++e) {
        triangle_primal_dual_hessian(f[e], model.shape_gradients()[e], w[e], lambda[e], block);
        scatter_upper(e, block);
      }
      set_pinned_identity();
      if (!factor()) {
        return best_or(PrimalDualOutcome::failed,
                       cat("primal-dual Newton matrix not positive definite at step ", steps));
      }
      ++steps;
    }
    // Predictor (affine scaling, μ = 0): M Δx = −c.
    dx_aff = -cost;
    cholesky->solve(dx_aff);
    dx_aff *= solve_scale;
    double alpha_p = 1.0, alpha_d = 1.0;
    for (int e = 0; e < m; ++e) {
      df[e] = gradient_of(dx_aff, e);  // ΔF is linear in Δx, as F is in x
      dg_aff[e] = gram_change(e, df[e]);
      dlambda[e] = -lambda[e] - symmetric_part(lambda[e] * dg_aff[e] * w[e]);
      alpha_p = primal_step_limit(f[e], df[e], sigma, alpha_p);
      alpha_d = dual_step_limit(lambda[e], dlambda[e], alpha_d);
    }
    double gap_aff = 0;
    for (int e = 0; e < m; ++e) {
      gap_aff += pair_product(lambda[e] + alpha_d * dlambda[e],
                              strain_gram_matrix(f[e] + alpha_p * df[e], sigma));
    }
    // Mehrotra's centring; once the gap is small enough only stationarity is left to fix, and
    // shrinking μ further would only push the duals into their boundary.
    const bool gap_done = gap <= gap_target;
    const double centring = gap_done ? 1.0 : std::clamp(std::pow(gap_aff / gap, 3), 0.0, 1.0);
    // Corrector: target σμ and cancel the second-order term ΔΛ_aff ΔG_aff.
    rhs = -cost;
    for (int e = 0; e < m; ++e) {
      // Second-order terms of the predictor: the product ΔΛ·ΔG (Mehrotra) and, since G is
      // quadratic in x, ΔG's own second-order part −ΔFᵀΔF.
      correction[e] = symmetric_part(dlambda[e] * dg_aff[e] * w[e]) -
                      symmetric_part(lambda[e] * (df[e].transpose() * df[e]) * w[e]);
      add_gram_gradient(e, f[e], correction[e], rhs);
    }
    rhs -= centring * mu * barrier_gradient;
    cholesky->solve(rhs);
    rhs *= solve_scale;
    const Eigen::VectorXd& dx = rhs;
    alpha_p = 1.0 / 0.99;
    alpha_d = 1.0 / 0.99;
    for (int e = 0; e < m; ++e) {
      df[e] = gradient_of(dx, e);
      const Eigen::Matrix2d dg = gram_change(e, df[e]);
      dlambda[e] =
          centring * mu * w[e] - lambda[e] - symmetric_part(lambda[e] * dg * w[e]) - correction[e];
      alpha_p = primal_step_limit(f[e], df[e], sigma, alpha_p);
      alpha_d = dual_step_limit(lambda[e], dlambda[e], alpha_d);
    }
    alpha_p = std::min(1.0, 0.99 * alpha_p);
    alpha_d = std::min(1.0, 0.99 * alpha_d);
    if (trace) {
      log::debug(cat("ipm PD   sigma ", centring, " alpha_p ", alpha_p, " alpha_d ", alpha_d));
    }
    if (alpha_p < 1e-10 && alpha_d < 1e-10) {
      return best_or(PrimalDualOutcome::stalled, cat("primal-dual steps vanished at step ", steps));
    }
    x += alpha_p * dx;
    for (int e = 0; e < m; ++e) lambda[e] += alpha_d * dlambda[e];
    if (!update_primal()) {
      return best_or(PrimalDualOutcome::failed,
                     cat("primal-dual step left the feasible set at step ", steps));
    }
    double new_gap = 0;
    for (int e = 0; e < m; ++e) new_gap += pair_product(lambda[e], gram[e]);
    for (int e = 0; e < m; ++e) {
      lambda[e] =
          clip_to_neighbourhood(lambda[e], gram[e], new_gap / (2.0 * m), options.neighbourhood);
    }
  }
  return best_or(PrimalDualOutcome::stalled,
                 cat("primal-dual: no convergence in ", options.max_newton_steps, " Newton steps"));
}

SimResult IpmSolver::Impl::run(const std::vector<GraspPoint>& grasps, const IpmOptions& options) {
  SimResult result;
  std::fill(pinned.begin(), pinned.end(), 0);
  for (const auto& g : grasps) pinned[g.vertex] = 1;
  Eigen::VectorXd x = initial_positions(grasps);
  Eigen::VectorXd cost = Eigen::VectorXd::Zero(n);  // ∂(Σz)/∂x on free coordinates
  for (int v = 0; v < model.vertex_count(); ++v) {
    if (!pinned[v]) cost[3 * v + 2] = 1.0;
  }
  const double sigma = model.sigma();
  const double m = model.triangle_count();
  int steps = 0;
  const bool trace = log::level() == log::Level::debug;

  auto finish = [&](SolveStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    result.positions_m = positions_of(x);
    result.objective_m = result.positions_m.row(2).sum();
    result.max_strain = model.max_strain(result.positions_m);
    result.iterations = steps;
    return result;
  };

  // Backtracking line search on f(x) = t·cᵀx + φ(x) (+ t·s in Phase I), feasibility first.
  // Returns the accepted step length, 0 on failure.
  auto line_search = [&](bool free_bound, double t, double& bound, double bound_step,
                         double barrier_now, double slope, double decrement) -> double {
    double alpha = 1.0;
    for (int halvings = 0; halvings < 60; ++halvings, alpha *= 0.5) {
      trial_x = x + alpha * step_x;
      const double trial_bound = free_bound ? bound + alpha * bound_step : bound;
      if (free_bound && !(trial_bound > 0)) continue;
      double barrier_trial;
      if (!barrier_value(trial_x, trial_bound, free_bound, barrier_trial)) continue;
      const double linear = free_bound ? t * alpha * bound_step : t * alpha * cost.dot(step_x);
      const double change = linear + (barrier_trial - barrier_now);
      // Inside the region of quadratic convergence a full step is safe (self-concordance);
      // rounding would otherwise make the Armijo test reject it at tiny decrements.
      if (change <= 0.25 * alpha * slope || (alpha == 1.0 && decrement < 0.2)) {
        x.swap(trial_x);
        if (free_bound) bound = trial_bound;
        return alpha;
      }
    }
    return 0.0;
  };

  // ---- Phase I: find a strictly feasible start, or certify infeasibility. ----
  double start_strain = model.max_strain(positions_of(x));
  const double comfortable = sigma - 0.25 * (sigma - 1.0);
  if (!(start_strain < comfortable)) {
    double s = 1.02 * start_strain + 1e-3;
    double t = 1.0;
    bool found = false;
    while (steps < options.max_newton_steps) {
      double grad_s, h_ss;
      if (!assemble(x, s, true, grad_s, h_ss) || !factor()) {
        return finish(SolveStatus::numerical_failure,
                      cat("Phase I: Newton matrix not positive definite at step ", steps));
      }
      ++steps;
      // Bordered system [[Hxx, h],[hᵀ, hss]]: y = Hxx⁻¹h, Schur complement hss − hᵀy.
      step_x = h_xs;
      cholesky->solve(step_x);
      const double schur = h_ss - h_xs.dot(step_x);
      if (!(schur > 0)) {
        return finish(SolveStatus::numerical_failure, "Phase I: bordered system is singular");
      }
      // u = H⁻¹ e_s, w = H⁻¹ ∇ψ.
      const double u_s = 1.0 / schur;
      u = -step_x * u_s;
      w = gradient;
      cholesky->solve(w);
      const double w_s = (grad_s - h_xs.dot(w)) / schur;
      w -= step_x * w_s;
      const double c_u = u_s, c_w = w_s, g_w = gradient.dot(w) + grad_s * w_s;
      // λ(t)² = t²·cᵀu + 2t·cᵀw + gᵀw; long steps in t once centred, as in Phase II.
      auto decrement_at = [&](double tt) { return newton_decrement(tt, c_u, c_w, g_w); };
      if (steps == 1) t = std::max(1e-6, -c_w / c_u);
      // The infeasibility certificate needs a well-centred iterate (λ ≤ 1): there the gap of the
      // Phase I problem is at most (νm + 2λ√(νm))/t, so min s ≥ s − gap.
      double decrement = decrement_at(t);
      const double phase1_centred = std::min(options.centred, 1.0);
      if (decrement <= phase1_centred) {
        const double gap =
            (kBarrierParameterPhase1 * m + 2 * decrement * std::sqrt(kBarrierParameterPhase1 * m)) /
            t;
        if (s - gap > sigma) {
          return finish(SolveStatus::infeasible,
                        cat("grasps are infeasible: the cloth must stretch at least ", s - gap,
                            " > sigma ", sigma, " (grippers farther apart than it reaches)"));
        }
        if (gap < 1e-9 * sigma && s >= sigma) {
          return finish(SolveStatus::infeasible,
                        cat("grasps are at the limit of reach: minimal strain ", s,
                            " is not below sigma ", sigma));
        }
        t *= options.growth;
        decrement = decrement_at(t);
      }
      const double decrement2 = decrement * decrement;
      const double gap = kBarrierParameterPhase1 * m / t;
      step_x = -(t * u + w);
      const double step_s = -(t * u_s + w_s);
      double barrier_now;
      barrier_value(x, s, true, barrier_now);
      const double alpha = line_search(true, t, s, step_s, barrier_now, -decrement2, decrement);
      if (trace) {
        log::debug(cat("ipm I step ", steps, " t ", t, " s ", s, " gap ", gap, " lambda ",
                       decrement, " alpha ", alpha));
      }
      if (alpha == 0.0) {
        return finish(SolveStatus::numerical_failure,
                      cat("Phase I: line search failed at step ", steps));
      }
      if (s < sigma && (s <= comfortable || gap < 0.5 * (sigma - s))) {
        found = true;
        break;
      }
    }
    if (!found) {
      return finish(SolveStatus::iteration_limit,
                    cat("Phase I found no strictly feasible start in ", steps, " Newton steps"));
    }
  }

  // ---- Phase II ----
  if (options.method == IpmMethod::primal_dual) {
    const Eigen::VectorXd feasible_start = x;
    std::string message;
    const auto outcome = primal_dual(x, cost, options, steps, trace, message);
    if (outcome == PrimalDualOutcome::converged) return finish(SolveStatus::optimal, message);
    // A stalled or failed primal-dual run falls back to the barrier method, which is slower
    // but monotone (every step decreases its merit function).
    if (trace) log::debug(cat("ipm PD gave up (", message, "); barrier from the start"));
    x = feasible_start;
  }
  // Barrier path following on t·Σz + Σ_e −log det(σ²I − FᵀF).
  double t = 0;  // chosen from the first step's least-squares fit to the central path
  int steps_at_final = 0, stalled_steps = 0;
  double last_decrement = std::numeric_limits<double>::infinity();
  while (steps < options.max_newton_steps) {
    double unused_s, unused_ss;
    if (!assemble(x, sigma, false, unused_s, unused_ss) || !factor()) {
      return finish(SolveStatus::numerical_failure,
                    cat("Newton matrix not positive definite at step ", steps));
    }
    ++steps;
    u = cost;
    cholesky->solve(u);
    w = gradient;
    cholesky->solve(w);
    const double c_u = cost.dot(u), c_w = cost.dot(w), g_w = gradient.dot(w);
    if (!(c_u > 0) || !std::isfinite(c_w) || !std::isfinite(g_w)) {
      return finish(SolveStatus::numerical_failure, cat("non-finite Newton step at ", steps));
    }
    const double objective = objective_of(x);
    const double t_final =
        kBarrierParameterPhase2 * m / (options.relative_gap * (1.0 + std::abs(objective)));
    if (t == 0) t = std::clamp(-c_w / c_u, 1e-6, t_final);  // argmin_t λ(t)
    auto decrement_at = [&](double tt) { return newton_decrement(tt, c_u, c_w, g_w); };
    double decrement = decrement_at(t);
    // At t_final the decrement is computed from t·c + ∇φ, whose terms are up to 1/slack of the
    // nearly active triangles, and rounding can keep it from falling below ~1; within the
    // centring threshold (or after a few steps at t_final, when it is as centred as rounding
    // allows) the gap is at most (νm + 2λ√(νm))/t, reported in the message.
    // t_final moves with the objective; within 1% of it counts as there.
    const bool at_final = t >= 0.99 * t_final;
    if (at_final) ++steps_at_final;
    // The same rounding floor can appear before t_final: a decrement that no longer falls
    // (< 5% per step, three steps running) is as centred as this t allows.
    stalled_steps = decrement > 0.95 * last_decrement ? stalled_steps + 1 : 0;
    last_decrement = decrement;
    const bool centred =
        decrement <= options.centred || (stalled_steps >= 3 && decrement <= 4 * options.centred);
    if (at_final && (centred || steps_at_final > 5)) {
      const double gap =
          (kBarrierParameterPhase2 * m + 2 * decrement * std::sqrt(kBarrierParameterPhase2 * m)) /
          t;
      return finish(SolveStatus::optimal, cat("optimal: duality gap <= ", gap, " m"));
    }
    // Close enough to the central point of t: move t on (long step), reusing this
    // factorisation for the Newton step towards the new central point.
    if (centred && !at_final) {
      t = std::min(t * options.growth, t_final);
      decrement = decrement_at(t);
      stalled_steps = 0;
      last_decrement = std::numeric_limits<double>::infinity();
    }
    const double decrement2 = decrement * decrement;
    step_x = -(t * u + w);
    double barrier_now;
    barrier_value(x, sigma, false, barrier_now);
    double unused_bound = sigma;
    const double alpha =
        line_search(false, t, unused_bound, 0.0, barrier_now, -decrement2, decrement);
    if (trace)
      log::debug(cat("ipm II step ", steps, " t ", t, " lambda ", decrement, " alpha ", alpha));
    if (alpha == 0.0) {
      return finish(SolveStatus::numerical_failure, cat("line search failed at step ", steps));
    }
  }
  return finish(SolveStatus::iteration_limit,
                cat("no convergence in ", options.max_newton_steps, " Newton steps"));
}

namespace {

// When every gripper lies on one vertical line (one grasp) or in one vertical plane, the problem
// is symmetric under rotations about that line / reflection through that plane, and projecting
// an optimum onto it keeps it optimal (z is unchanged) and feasible (σ_max(PF) ≤ σ_max(F) for
// an orthogonal projection P). The projected optimum is the symmetric one a central-path method
// converges to, so the result does not depend on which optimum the iterations ended near.
void project_onto_symmetry(const std::vector<GraspPoint>& grasps, Eigen::Matrix3Xd& positions) {
  const Eigen::Vector2d origin = grasps.front().position_m.head<2>();
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();
  for (const auto& g : grasps) {
    const Eigen::Vector2d d = g.position_m.head<2>() - origin;
    if (d.norm() > direction.norm()) direction = d;
  }
  if (direction.norm() < 1e-9) {
    positions.topRows<2>().colwise() = origin;
    return;
  }
  direction.normalize();
  const Eigen::Vector2d normal(-direction.y(), direction.x());
  for (const auto& g : grasps) {
    if (std::abs((g.position_m.head<2>() - origin).dot(normal)) > 1e-9) return;  // no plane
  }
  for (Eigen::Index v = 0; v < positions.cols(); ++v) {
    const double off = (positions.col(v).head<2>() - origin).dot(normal);
    positions.col(v).head<2>() -= off * normal;
  }
}

}  // namespace

IpmSolver::IpmSolver(const ClothModel& model, IpmOptions options)
    : impl_(std::make_unique<Impl>(model, options.backend)), options_(options) {}

IpmSolver::~IpmSolver() = default;

SimResult IpmSolver::solve(const std::vector<GraspPoint>& grasps) {
  const auto start = std::chrono::steady_clock::now();
  if (auto status = impl_->model.check_grasps(grasps); !status) {
    SimResult rejected;
    rejected.status = SolveStatus::invalid_input;
    rejected.message = status.error().message;
    return rejected;
  }
  SimResult result = impl_->run(grasps, options_);
  if (result.optimal()) {
    project_onto_symmetry(grasps, result.positions_m);
    result.max_strain = impl_->model.max_strain(result.positions_m);
  }
  result.solve_ms = elapsed_ms(start);
  return result;
}

}  // namespace unfurl::sim
