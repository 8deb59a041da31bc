// The supernodal backend against CHOLMOD on mesh-shaped and random SPD matrices.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <set>

#include "test_meshes.hpp"
#include "unfurl/sim/block_cholesky.hpp"

namespace unfurl::sim {
namespace {

// A symmetric matrix (dense, for residuals) with an explicit pattern that may hold zeros.
struct TestMatrix {
  Eigen::MatrixXd dense;
  std::set<std::pair<int, int>> pattern;  // (row, col), row ≤ col
  std::vector<int> col_start, row_index;
  std::vector<double> values;

  int n() const { return static_cast<int>(dense.rows()); }
  void build() {  // CSC of the upper triangle over `pattern`, diagonal always included
    const int size = n();
    for (int j = 0; j < size; ++j) pattern.insert({j, j});
    std::vector<std::vector<int>> rows(size);
    for (const auto& [i, j] : pattern) rows[j].push_back(i);
    col_start.assign(size + 1, 0);
    row_index.clear();
    for (int j = 0; j < size; ++j) {
      std::sort(rows[j].begin(), rows[j].end());
      for (int i : rows[j]) row_index.push_back(i);
      col_start[j + 1] = static_cast<int>(row_index.size());
    }
    refresh_values();
  }
  void refresh_values() {
    values.clear();
    for (int j = 0; j < n(); ++j) {
      for (int p = col_start[j]; p < col_start[j + 1]; ++p)
        values.push_back(dense(row_index[p], j));
    }
  }
};

// Σ over triangles of random 9×9 SPD blocks plus `shift`·I, on the solver's pattern.
TestMatrix mesh_matrix(const garment::Mesh& mesh, std::mt19937& rng, double shift) {
  std::normal_distribution<double> normal;
  const int n = 3 * mesh.vertex_count();
  TestMatrix m;
  m.dense = shift * Eigen::MatrixXd::Identity(n, n);
  for (const auto& t : mesh.triangles) {
    Eigen::Matrix<double, 9, 9> b;
    for (int k = 0; k < 81; ++k) b.data()[k] = normal(rng);
    const Eigen::Matrix<double, 9, 9> block = b * b.transpose() / 9.0;
    for (int p = 0; p < 9; ++p) {
      for (int q = 0; q < 9; ++q) {
        const int gi = 3 * t[p / 3] + p % 3, gj = 3 * t[q / 3] + q % 3;
        m.dense(gi, gj) += block(p, q);
        if (gi <= gj) m.pattern.insert({gi, gj});
      }
    }
  }
  m.build();
  return m;
}

// Rows and columns of the pinned vertices become identity; they stay in the pattern.
void pin(TestMatrix& m, const std::vector<int>& vertices) {
  for (int v : vertices) {
    for (int r = 0; r < 3; ++r) {
      m.dense.row(3 * v + r).setZero();
      m.dense.col(3 * v + r).setZero();
      m.dense(3 * v + r, 3 * v + r) = 1.0;
    }
  }
  m.refresh_values();
}

// Random symmetric pattern of dense block×block blocks, diagonally dominant values.
TestMatrix random_matrix(int blocks, int block, double density, std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0), coin(0.0, 1.0);
  const int n = blocks * block;
  TestMatrix m;
  m.dense.setZero(n, n);
  for (int jb = 0; jb < blocks; ++jb) {
    for (int ib = 0; ib <= jb; ++ib) {
      if (ib != jb && coin(rng) > density) continue;
      for (int r = 0; r < block; ++r) {
        for (int s = 0; s < block; ++s) {
          const int i = block * ib + r, j = block * jb + s;
          if (i > j) continue;
          const double v = uniform(rng);
          m.dense(i, j) = m.dense(j, i) = v;
          m.pattern.insert({i, j});
        }
      }
    }
  }
  for (int i = 0; i < n; ++i) m.dense(i, i) = m.dense.row(i).cwiseAbs().sum() + 0.5;
  m.build();
  return m;
}

Eigen::VectorXd random_vector(int n, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = normal(rng);
  return v;
}

double relative_residual(const TestMatrix& m, const Eigen::VectorXd& x, const Eigen::VectorXd& b) {
  return (m.dense * x - b).norm() / b.norm();
}

// Factorises with both backends, solves for a random right-hand side and checks both agree.
void expect_matches_cholmod(BlockCholesky& ours, const TestMatrix& m, std::mt19937& rng,
                            bool analyze = true) {
  auto cholmod = make_sparse_cholesky(CholeskyBackend::cholmod);
  cholmod->analyze(m.n(), m.col_start.data(), m.row_index.data());
  if (analyze) ours.analyze(m.n(), m.col_start.data(), m.row_index.data());
  ASSERT_EQ(cholmod->factorize(m.values.data()), FactorStatus::ok);
  ASSERT_EQ(ours.factorize(m.values.data()), FactorStatus::ok);
  const Eigen::VectorXd b = random_vector(m.n(), rng);
  Eigen::VectorXd x = b, reference = b;
  ours.solve(x);
  cholmod->solve(reference);
  EXPECT_LE(relative_residual(m, x, b), 1e-10);
  EXPECT_LE((x - reference).norm(), 1e-9 * reference.norm());
}

TEST(BlockCholesky, MeshMatricesMatchCholmod) {
  std::mt19937 rng(1);
  for (const auto& [nx, ny] : {std::pair{2, 2}, {4, 3}, {10, 7}, {20, 14}}) {
    SCOPED_TRACE(::testing::Message() << nx << "x" << ny);
    const TestMatrix m = mesh_matrix(testing::two_sided_grid(0.6, 0.4, nx, ny), rng, 0.5);
    BlockCholesky ours;
    expect_matches_cholmod(ours, m, rng);
    EXPECT_EQ(ours.block_size(), 3);
    EXPECT_LT(ours.supernode_count(), m.n() / 3);  // supernodes do group vertices
    // The factor has at least A's lower triangle and is in the range of CHOLMOD's (both AMD,
    // ours on the block graph plus amalgamation zeros).
    auto cholmod = make_sparse_cholesky(CholeskyBackend::cholmod);
    cholmod->analyze(m.n(), m.col_start.data(), m.row_index.data());
    ASSERT_EQ(cholmod->factorize(m.values.data()), FactorStatus::ok);
    EXPECT_GE(ours.factor_nonzeros(), static_cast<long>(m.values.size()));
    EXPECT_GE(ours.factor_nonzeros(), cholmod->factor_nonzeros() * 0.7);
    EXPECT_LE(ours.factor_nonzeros(), cholmod->factor_nonzeros() * 1.6);
  }
}

TEST(BlockCholesky, RefactorisingWithNewValuesOnThePattern) {
  std::mt19937 rng(2);
  const auto mesh = testing::two_sided_grid(0.6, 0.4, 10, 7);
  const TestMatrix first = mesh_matrix(mesh, rng, 0.5);
  BlockCholesky ours;
  ours.analyze(first.n(), first.col_start.data(), first.row_index.data());
  for (int round = 0; round < 4; ++round) {
    TestMatrix m = mesh_matrix(mesh, rng, 0.1 + round);
    ASSERT_EQ(m.row_index, first.row_index);
    // The pattern arrays of `first` stay the analysed ones; only values change.
    m.col_start = first.col_start;
    m.row_index = first.row_index;
    expect_matches_cholmod(ours, m, rng, /*analyze=*/false);
    // Several solves on one factorisation.
    const Eigen::VectorXd b = random_vector(m.n(), rng);
    Eigen::VectorXd x = b;
    ours.solve(x);
    EXPECT_LE(relative_residual(m, x, b), 1e-10);
  }
}

TEST(BlockCholesky, PinnedVerticesGetIdentityRows) {
  std::mt19937 rng(3);
  const auto mesh = testing::two_sided_grid(0.6, 0.4, 10, 7);
  TestMatrix m = mesh_matrix(mesh, rng, 0.2);
  pin(m, {0, 10, 60, 141});
  BlockCholesky ours;
  expect_matches_cholmod(ours, m, rng);
  EXPECT_EQ(ours.block_size(), 3);  // explicit zeros keep the block pattern
  const Eigen::VectorXd b = random_vector(m.n(), rng);
  Eigen::VectorXd x = b;
  ours.solve(x);
  for (int v : {0, 10, 60, 141}) {
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(x[3 * v + r], b[3 * v + r], 1e-12);
  }
}

TEST(BlockCholesky, NotPositiveDefiniteIsReportedAndKeepsThePreviousFactor) {
  std::mt19937 rng(4);
  const auto mesh = testing::two_sided_grid(0.6, 0.4, 6, 4);
  const TestMatrix good = mesh_matrix(mesh, rng, 0.5);
  BlockCholesky ours;
  ours.analyze(good.n(), good.col_start.data(), good.row_index.data());
  ASSERT_EQ(ours.factorize(good.values.data()), FactorStatus::ok);

  // Shift just past the smallest eigenvalue: indefinite, but every diagonal entry stays positive.
  TestMatrix bad = good;
  const double lowest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(good.dense).eigenvalues()[0];
  bad.dense -= (lowest + 1e-3) * Eigen::MatrixXd::Identity(good.n(), good.n());
  ASSERT_GT(bad.dense.diagonal().minCoeff(), 0.0);
  bad.refresh_values();
  EXPECT_EQ(ours.factorize(bad.values.data()), FactorStatus::not_positive_definite);
  auto cholmod = make_sparse_cholesky(CholeskyBackend::cholmod);
  cholmod->analyze(bad.n(), bad.col_start.data(), bad.row_index.data());
  EXPECT_EQ(cholmod->factorize(bad.values.data()), FactorStatus::not_positive_definite);

  // A negative pivot right at the start.
  TestMatrix negative = good;
  negative.dense(5, 5) = -1.0;
  negative.refresh_values();
  EXPECT_EQ(ours.factorize(negative.values.data()), FactorStatus::not_positive_definite);

  // solve() still uses the last successful factorisation.
  const Eigen::VectorXd b = random_vector(good.n(), rng);
  Eigen::VectorXd x = b;
  ours.solve(x);
  EXPECT_LE(relative_residual(good, x, b), 1e-10);

  // And a later good matrix factorises again.
  TestMatrix shifted = good;
  shifted.dense += Eigen::MatrixXd::Identity(good.n(), good.n());
  shifted.refresh_values();
  expect_matches_cholmod(ours, shifted, rng, /*analyze=*/false);
}

TEST(BlockCholesky, RandomBlockPatternsMatchCholmod) {
  std::mt19937 rng(5);
  for (int round = 0; round < 12; ++round) {
    const int blocks = std::vector<int>{1, 2, 5, 17, 40, 90}[round % 6];
    const double density = round < 6 ? 0.05 : 0.4;
    SCOPED_TRACE(::testing::Message() << blocks << " blocks, density " << density);
    const TestMatrix m = random_matrix(blocks, 3, density, rng);
    BlockCholesky ours;
    expect_matches_cholmod(ours, m, rng);
    EXPECT_EQ(ours.block_size(), 3);
  }
}

TEST(BlockCholesky, RandomScalarPatternsMatchCholmod) {
  std::mt19937 rng(6);
  for (int round = 0; round < 12; ++round) {
    const int n = std::vector<int>{1, 2, 7, 30, 99, 250}[round % 6];
    const double density = round < 6 ? 0.03 : 0.3;
    SCOPED_TRACE(::testing::Message() << "n " << n << ", density " << density);
    const TestMatrix m = random_matrix(n, 1, density, rng);
    BlockCholesky ours;
    expect_matches_cholmod(ours, m, rng);
    if (n > 3) {
      EXPECT_EQ(ours.block_size(), 1);
    }
  }
}

TEST(BlockCholesky, AlmostBlockedPatternFallsBackToScalarBlocks) {
  std::mt19937 rng(7);
  TestMatrix m = mesh_matrix(testing::two_sided_grid(0.6, 0.4, 4, 3), rng, 0.5);
  // Drop one off-diagonal entry of a 3×3 block (and its value) from the pattern.
  const auto victim = std::find_if(m.pattern.begin(), m.pattern.end(),
                                   [](const auto& e) { return e.second / 3 != e.first / 3; });
  ASSERT_NE(victim, m.pattern.end());
  m.dense(victim->first, victim->second) = m.dense(victim->second, victim->first) = 0;
  m.pattern.erase(victim);
  m.build();
  BlockCholesky ours;
  expect_matches_cholmod(ours, m, rng);
  EXPECT_EQ(ours.block_size(), 1);
}

TEST(BlockCholesky, OptionsDoNotChangeTheAnswer) {
  std::mt19937 rng(8);
  const TestMatrix m = mesh_matrix(testing::two_sided_grid(0.6, 0.4, 10, 7), rng, 0.5);
  BlockCholeskyOptions amalgamate;
  amalgamate.relax = true;
  BlockCholeskyOptions scalar;
  scalar.force_scalar = true;
  BlockCholeskyOptions unrefined;
  unrefined.refine_steps = 0;
  BlockCholesky relaxed(amalgamate), plain, scalar_blocks(scalar), single_pass(unrefined);
  expect_matches_cholmod(relaxed, m, rng);
  expect_matches_cholmod(plain, m, rng);
  expect_matches_cholmod(scalar_blocks, m, rng);
  expect_matches_cholmod(single_pass, m, rng);
  EXPECT_EQ(scalar_blocks.block_size(), 1);
  EXPECT_LT(relaxed.supernode_count(), plain.supernode_count());
  EXPECT_GE(relaxed.factor_nonzeros(), plain.factor_nonzeros());
}

TEST(BlockCholesky, DenseMatrixIsOneSupernode) {
  std::mt19937 rng(9);
  const TestMatrix m = random_matrix(30, 1, 1.0, rng);
  BlockCholesky ours;
  expect_matches_cholmod(ours, m, rng);
  EXPECT_EQ(ours.supernode_count(), 1);
  EXPECT_EQ(ours.factor_nonzeros(), 30 * 31 / 2);
}

TEST(BlockCholesky, RejectsLowerTriangleInput) {
  const std::vector<int> col_start = {0, 2, 3};
  const std::vector<int> row_index = {0, 1, 1};  // (1, 0) is below the diagonal
  BlockCholesky ours;
  EXPECT_THROW(ours.analyze(2, col_start.data(), row_index.data()), std::invalid_argument);
}

TEST(BlockCholesky, IsASparseCholeskyBackend) {
  CholeskyBackend backend;
  ASSERT_TRUE(parse_cholesky_backend("supernodal", backend));
  EXPECT_EQ(backend, CholeskyBackend::supernodal);
  EXPECT_EQ(to_string(backend), "supernodal");
  EXPECT_STREQ(make_sparse_cholesky(backend)->name(), "supernodal");
}

}  // namespace
}  // namespace unfurl::sim
