// The per-triangle barrier ψ(F, b) = −log det(b²I₂ − FᵀF) and its derivatives with respect to
// the triangle's nine vertex coordinates (and the bound b in Phase I). Internal to sim.
//
// With G = b²I − FᵀF, W = G⁻¹, Q = F W (rows q_r), g the 3×2 shape gradients (rows g_v):
//   ∂ψ/∂x_(v,r)            = 2 g_v·q_r
//   ∂²ψ/∂x_(a,r)∂x_(b,s)   = 2 (g_aᵀ W g_b)(δ_rs + f_rᵀ W f_s) + 2 (g_a·q_s)(g_b·q_r)
//   ∂ψ/∂b = −2b tr W,  ∂²ψ/∂b² = −2 tr W + 4b² tr W²,  ∂²ψ/∂b∂x_(v,r) = −4b g_v·(W q_r)
// (from dψ = 2 tr(W Fᵀ dF) and dW = W (dFᵀF + FᵀdF) W).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

namespace unfurl::sim {

// The upper half (p ≤ q, row by row) of a symmetric 9×9 triangle block.
constexpr int kTriangleUpperEntries = 45;
using TriangleUpper = std::array<double, kTriangleUpperEntries>;

struct TriangleDerivatives {
  Eigen::Matrix<double, 9, 1> gradient;     // index 3·k + r: k-th vertex of the triangle, axis r
  TriangleUpper hessian;                    // upper half of the 9×9 Hessian
  Eigen::Matrix<double, 9, 1> cross_bound;  // Phase I only
  double gradient_bound = 0;
  double hessian_bound = 0;
};

// G = b²I − FᵀF as (g00, g11, g01) and whether it is positive definite (strictly inside).
inline bool strain_gram(const Eigen::Matrix<double, 3, 2>& f, double bound, double& g00,
                        double& g11, double& g01, double& det) {
  const double b2 = bound * bound;
  g00 = b2 - f.col(0).squaredNorm();
  g11 = b2 - f.col(1).squaredNorm();
  g01 = -f.col(0).dot(f.col(1));
  det = g00 * g11 - g01 * g01;
  return g00 > 0 && det > 0;
}

inline bool strictly_inside(const Eigen::Matrix<double, 3, 2>& f, double bound) {
  double g00, g11, g01, det;
  return strain_gram(f, bound, g00, g11, g01, det);
}

// W = (b²I − FᵀF)⁻¹; false when the triangle is not strictly inside.
inline bool strain_gram_inverse(const Eigen::Matrix<double, 3, 2>& f, double bound,
                                Eigen::Matrix2d& w) {
  double g00, g11, g01, det;
  if (!strain_gram(f, bound, g00, g11, g01, det)) return false;
  w << g11 / det, -g01 / det, -g01 / det, g00 / det;
  return true;
}

inline bool triangle_barrier_value(const Eigen::Matrix<double, 3, 2>& f, double bound,
                                   double& value) {
  double g00, g11, g01, det;
  if (!strain_gram(f, bound, g00, g11, g01, det)) return false;
  value = -std::log(det);
  return true;
}

// The primal-dual (HKM-type) Newton matrix of one triangle for the constraint
// G(F) = σ²I − FᵀF ⪰ 0 with dual Λ ⪰ 0 and W = G⁻¹: with S(dF) = dFᵀF + FᵀdF,
//   H[dF, dF'] = 2 tr(Λ dFᵀdF') + ½[tr(S Λ S' W) + tr(S W S' Λ)],
// the Hessian of the Lagrangian plus the symmetrised linearisation of Λ G = μI. With Λ = μW it
// is μ times the barrier Hessian above. In vertex coordinates (dF = e_r g_aᵀ, f_r the rows of F)
// the second term expands into 3×3 products of g, F, Λ and W (T below).
inline void triangle_primal_dual_hessian(const Eigen::Matrix<double, 3, 2>& f,
                                         const Eigen::Matrix<double, 3, 2>& g,
                                         const Eigen::Matrix2d& w, const Eigen::Matrix2d& lambda,
                                         TriangleUpper& out) {
  // T(P,Q)[(a,r),(b,s)] = B_P(b,r)B_Q(a,s) + Q_P(r,s)A_Q(a,b) + A_P(a,b)Q_Q(r,s) + B_P(a,s)B_Q(b,r)
  // with A_P(a,b) = g_aᵀ P g_b, B_P(a,r) = g_aᵀ P f_r, Q_P(r,s) = f_rᵀ P f_s. T(Λ,W) and T(W,Λ)
  // have the same four products (pairwise swapped), so the symmetrisation is T(Λ,W) itself.
  const Eigen::Matrix<double, 3, 2> f_l = f * lambda, f_w = f * w;
  const Eigen::Matrix3d q_l = f_l * f.transpose();
  const Eigen::Matrix3d q_w = f_w * f.transpose();
  const Eigen::Matrix<double, 2, 2> g01 = g.topRows<2>();
  const Eigen::Matrix2d a_l = g01 * lambda * g01.transpose();
  const Eigen::Matrix2d a_w = g01 * w * g01.transpose();
  const Eigen::Matrix<double, 2, 3> b_l = g01 * f_l.transpose();
  const Eigen::Matrix<double, 2, 3> b_w = g01 * f_w.transpose();
  // The 3×3 block of vertices (a, b), computed only for a, b ∈ {0, 1}: the rows of g sum to zero
  // (linear shape functions), so Σ_a H_(a,b) = 0 gives every block of vertex 2 by sums.
  auto block = [&](int a, int b, Eigen::Matrix3d& out_block) {
    for (int r = 0; r < 3; ++r) {
      for (int s = 0; s < 3; ++s) {
        out_block(r, s) = (r == s ? 2 * a_l(a, b) : 0.0) + b_l(b, r) * b_w(a, s) +
                          q_l(r, s) * a_w(a, b) + a_l(a, b) * q_w(r, s) + b_l(a, s) * b_w(b, r);
      }
    }
  };
  Eigen::Matrix3d h00, h01, h11;
  block(0, 0, h00);
  block(0, 1, h01);
  block(1, 1, h11);
  const Eigen::Matrix3d h02 = -(h00 + h01);
  const Eigen::Matrix3d h12 = -(h01.transpose() + h11);
  const Eigen::Matrix3d h22 = -(h02 + h12);
  // Upper half, row by row: row (a, r) holds the diagonal block's s ≥ r, then the full blocks
  // to its right.
  const Eigen::Matrix3d* row_blocks[3][3] = {
      {&h00, &h01, &h02}, {nullptr, &h11, &h12}, {nullptr, nullptr, &h22}};
  int k = 0;
  for (int a = 0; a < 3; ++a) {
    for (int r = 0; r < 3; ++r) {
      for (int s = r; s < 3; ++s) out[k++] = (*row_blocks[a][a])(r, s);
      for (int b = a + 1; b < 3; ++b) {
        for (int s = 0; s < 3; ++s) out[k++] = (*row_blocks[a][b])(r, s);
      }
    }
  }
}

inline bool triangle_barrier_derivatives(const Eigen::Matrix<double, 3, 2>& f,
                                         const Eigen::Matrix<double, 3, 2>& g, double bound,
                                         bool with_bound, TriangleDerivatives& out) {
  Eigen::Matrix2d w;
  if (!strain_gram_inverse(f, bound, w)) return false;
  const Eigen::Matrix<double, 3, 2> q = f * w;
  const Eigen::Matrix3d beta = g * q.transpose();  // β_{a,r} = g_a·q_r
  for (int a = 0; a < 3; ++a) {
    for (int r = 0; r < 3; ++r) out.gradient[3 * a + r] = 2 * beta(a, r);
  }
  // The primal-dual block with Λ = W is this Hessian (see above).
  triangle_primal_dual_hessian(f, g, w, w, out.hessian);
  if (with_bound) {
    const Eigen::Matrix3d gamma = g * (q * w).transpose();  // g_v·(W q_r)
    for (int a = 0; a < 3; ++a) {
      for (int r = 0; r < 3; ++r) out.cross_bound[3 * a + r] = -4 * bound * gamma(a, r);
    }
    out.gradient_bound = -2 * bound * w.trace();
    out.hessian_bound = -2 * w.trace() + 4 * bound * bound * (w * w).trace();
  }
  return true;
}

}  // namespace unfurl::sim
