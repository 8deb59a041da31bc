// The per-triangle Newton blocks of the interior-point method against their definitions. The
// kernels are internal to sim (src/sim/triangle_barrier.hpp); the solver tests see them only
// through whole solves, where a wrong entry costs iterations rather than answers.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "../../src/sim/triangle_barrier.hpp"

namespace unfurl::sim {
namespace {

struct Triangle {
  Eigen::Matrix<double, 3, 2> f, g;
  Eigen::Matrix2d w;  // (σ²I − FᵀF)⁻¹
};

// Shape gradients of a random rest triangle (rows sum to zero, as ClothModel's do) and a random
// deformation gradient strictly inside the strain limit σ.
Triangle random_triangle(std::mt19937& rng, double sigma) {
  std::uniform_real_distribution<double> unit(-1, 1);
  Eigen::Matrix2d dm;
  dm << 0.05 + 0.02 * unit(rng), 0.02 * unit(rng), 0.0, 0.05 + 0.02 * unit(rng);
  Eigen::Matrix<double, 3, 2> k;
  k << -1, -1, 1, 0, 0, 1;
  Triangle t;
  t.g = k * dm.inverse();
  do {
    for (int i = 0; i < 6; ++i) t.f.data()[i] = 0.7 * unit(rng);
  } while (!strain_gram_inverse(t.f, sigma, t.w));
  return t;
}

Eigen::Matrix2d random_spd(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1, 1);
  Eigen::Matrix2d a;
  a << unit(rng), unit(rng), unit(rng), unit(rng);
  return a * a.transpose() + 0.1 * Eigen::Matrix2d::Identity();
}

// H[dF, dF'] = 2 tr(Λ dFᵀdF') + ½[tr(S Λ S' W) + tr(S W S' Λ)], S(dF) = dFᵀF + FᵀdF, for the
// vertex directions dF = e_r g_aᵀ, written out with dense 2×2 and 3×2 matrices.
Eigen::Matrix<double, 9, 9> hessian_by_definition(const Triangle& t,
                                                  const Eigen::Matrix2d& lambda) {
  auto direction = [&](int p) {
    Eigen::Matrix<double, 3, 2> d = Eigen::Matrix<double, 3, 2>::Zero();
    d.row(p % 3) = t.g.row(p / 3);
    return d;
  };
  Eigen::Matrix<double, 9, 9> h;
  for (int p = 0; p < 9; ++p) {
    for (int q = 0; q < 9; ++q) {
      const Eigen::Matrix<double, 3, 2> d = direction(p), e = direction(q);
      const Eigen::Matrix2d s = d.transpose() * t.f + t.f.transpose() * d;
      const Eigen::Matrix2d s2 = e.transpose() * t.f + t.f.transpose() * e;
      h(p, q) = 2 * (lambda * d.transpose() * e).trace() +
                0.5 * ((s * lambda * s2 * t.w).trace() + (s * t.w * s2 * lambda).trace());
    }
  }
  return h;
}

Eigen::Matrix<double, 9, 9> unpack(const TriangleUpper& upper) {
  Eigen::Matrix<double, 9, 9> h;
  int k = 0;
  for (int p = 0; p < 9; ++p) {
    for (int q = p; q < 9; ++q) h(p, q) = h(q, p) = upper[k++];
  }
  return h;
}

double relative_difference(const Eigen::Matrix<double, 9, 9>& a,
                           const Eigen::Matrix<double, 9, 9>& b) {
  return (a - b).norm() / b.norm();
}

TEST(TrianglePrimalDualHessian, MatchesItsDefinitionForAnyDual) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const Triangle t = random_triangle(rng, 1.03);
    const Eigen::Matrix2d lambda = random_spd(rng);
    TriangleUpper upper;
    triangle_primal_dual_hessian(t.f, t.g, t.w, lambda, upper);
    EXPECT_LT(relative_difference(unpack(upper), hessian_by_definition(t, lambda)), 1e-12)
        << "trial " << trial;
  }
}

TEST(TriangleBarrier, HessianIsTheDerivativeOfTheGradient) {
  // Central differences of the analytic gradient 2 g_v·q_r (O(h²) accurate) against the Hessian,
  // which is the primal-dual block with Λ = W.
  std::mt19937 rng(12);
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    const Triangle t = random_triangle(rng, 1.03);
    TriangleDerivatives at;
    ASSERT_TRUE(triangle_barrier_derivatives(t.f, t.g, 1.03, false, at));
    Eigen::Matrix<double, 9, 9> differences;
    for (int q = 0; q < 9; ++q) {
      Eigen::Matrix<double, 3, 2> step = Eigen::Matrix<double, 3, 2>::Zero();
      step.row(q % 3) = h * t.g.row(q / 3);  // vertex q/3 moved by h along axis q%3
      TriangleDerivatives plus, minus;
      ASSERT_TRUE(triangle_barrier_derivatives(t.f + step, t.g, 1.03, false, plus));
      ASSERT_TRUE(triangle_barrier_derivatives(t.f - step, t.g, 1.03, false, minus));
      differences.col(q) = (plus.gradient - minus.gradient) / (2 * h);
    }
    EXPECT_LT(relative_difference(unpack(at.hessian), differences), 1e-6) << "trial " << trial;
  }
}

TEST(TrianglePrimalDualHessian, OnTheCentralPathIsMuTimesTheBarrierHessian) {
  std::mt19937 rng(14);
  for (int trial = 0; trial < 50; ++trial) {
    const Triangle t = random_triangle(rng, 1.03);
    const double mu = 1e-3 * (1 + trial);
    TriangleUpper upper;
    triangle_primal_dual_hessian(t.f, t.g, t.w, mu * t.w, upper);
    EXPECT_LT(relative_difference(unpack(upper), mu * hessian_by_definition(t, t.w)), 1e-12)
        << "trial " << trial;
  }
}

TEST(TrianglePrimalDualHessian, BlocksOfOneVertexSumToZero) {
  // Moving all three vertices together (a translation) leaves F, hence every term, unchanged.
  std::mt19937 rng(13);
  const Triangle t = random_triangle(rng, 1.03);
  TriangleUpper upper;
  triangle_primal_dual_hessian(t.f, t.g, t.w, random_spd(rng), upper);
  const Eigen::Matrix<double, 9, 9> h = unpack(upper);
  for (int r = 0; r < 3; ++r) {
    Eigen::Matrix<double, 9, 1> translation = Eigen::Matrix<double, 9, 1>::Zero();
    for (int a = 0; a < 3; ++a) translation[3 * a + r] = 1;
    EXPECT_LT((h * translation).norm(), 1e-9 * h.norm()) << "axis " << r;
  }
}

}  // namespace
}  // namespace unfurl::sim
