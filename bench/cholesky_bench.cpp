// Factorise + solve of IPM-shaped Newton matrices with every SparseCholesky backend, and the
// supernodal backend's speed-up over CHOLMOD (simplicial) measured in the same run.
//
// The matrices: the solver's pattern (dense 9×9 block per triangle of a two-sided grid), values
// Σ over triangles of random 9×9 SPD blocks plus 0.01·I, two vertices pinned (identity rows), as
// the IPM does for grasped vertices.
//
//   build/bench/cholesky_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only]
//
// Names are mode:backend/size with size 0 = two_sided_grid(0.6, 0.4, 10, 7) (n = 426) and
// 1 = two_sided_grid(1.2, 0.8, 20, 14) (n = 1686); the speed-ups compare within a mode and size.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "unfurl/sim/block_cholesky.hpp"
#include "unfurl/sim/sparse_cholesky.hpp"

#include "median_reporter.hpp"
// The Makefile links one object per benchmark: take the test meshes' generator as source.
#include "../tests/sim/test_meshes.cpp"

namespace {

using unfurl::sim::BlockCholesky;
using unfurl::sim::BlockCholeskyOptions;
using unfurl::sim::CholeskyBackend;
using unfurl::sim::FactorStatus;
using unfurl::sim::SparseCholesky;

struct Problem {
  int n = 0;
  std::vector<int> col_start, row_index;
  std::vector<double> values;
  Eigen::VectorXd rhs;
};

Problem newton_like(double width_m, double height_m, int nx, int ny) {
  const auto mesh = unfurl::sim::testing::two_sided_grid(width_m, height_m, nx, ny);
  Problem p;
  p.n = 3 * mesh.vertex_count();
  std::vector<std::map<int, double>> cols(p.n);
  std::mt19937 rng(42);
  std::normal_distribution<double> normal;
  const std::vector<int> pinned = {0, nx};
  auto is_pinned = [&](int gi) {
    return std::find(pinned.begin(), pinned.end(), gi / 3) != pinned.end();
  };
  for (const auto& t : mesh.triangles) {
    Eigen::Matrix<double, 9, 9> b;
    for (int k = 0; k < 81; ++k) b.data()[k] = normal(rng);
    const Eigen::Matrix<double, 9, 9> block = b * b.transpose() / 9.0;
    for (int q = 0; q < 9; ++q) {
      for (int r = 0; r < 9; ++r) {
        const int gi = 3 * t[r / 3] + r % 3, gj = 3 * t[q / 3] + q % 3;
        if (gi > gj) continue;
        const bool zero = is_pinned(gi) || is_pinned(gj);
        cols[gj][gi] += zero ? 0.0 : block(r, q);
      }
    }
  }
  p.col_start.push_back(0);
  for (int j = 0; j < p.n; ++j) {
    cols[j][j] = is_pinned(j) ? 1.0 : cols[j][j] + 0.01;
    for (const auto& [i, v] : cols[j]) {
      p.row_index.push_back(i);
      p.values.push_back(v);
    }
    p.col_start.push_back(static_cast<int>(p.row_index.size()));
  }
  p.rhs.resize(p.n);
  for (int i = 0; i < p.n; ++i) p.rhs[i] = normal(rng);
  return p;
}

const Problem& problem(int size) {
  static const Problem small = newton_like(0.6, 0.4, 10, 7);   // 142 vertices, n = 426
  static const Problem large = newton_like(1.2, 0.8, 20, 14);  // 562 vertices, n = 1686
  return size == 0 ? small : large;
}

std::unique_ptr<SparseCholesky> make(const std::string& name) {
  if (name == "supernodal_relaxed") {  // CHOLMOD's amalgamation rule
    BlockCholeskyOptions options;
    options.relax = true;
    return std::make_unique<BlockCholesky>(options);
  }
  if (name == "supernodal_light") {  // gentler amalgamation
    BlockCholeskyOptions options;
    options.relax = true;
    options.relax_zeros[0] = 0.3;
    options.relax_zeros[1] = 0.05;
    options.relax_zeros[2] = 0.01;
    return std::make_unique<BlockCholesky>(options);
  }
  if (name == "supernodal_norefine") {
    BlockCholeskyOptions options;
    options.refine_steps = 0;
    return std::make_unique<BlockCholesky>(options);
  }
  if (name == "supernodal_scalar") {
    BlockCholeskyOptions options;
    options.force_scalar = true;
    return std::make_unique<BlockCholesky>(options);
  }
  CholeskyBackend backend;
  if (!unfurl::sim::parse_cholesky_backend(name, backend)) std::abort();
  return unfurl::sim::make_sparse_cholesky(backend);
}

// mode: 0 factorize + solve, 1 factorize only, 2 solve only.
void run(benchmark::State& state, const std::string& name, int mode) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  auto cholesky = make(name);
  cholesky->analyze(p.n, p.col_start.data(), p.row_index.data());
  Eigen::VectorXd x(p.n);
  if (cholesky->factorize(p.values.data()) != FactorStatus::ok) {
    state.SkipWithError("factorisation failed");
    return;
  }
  for (auto _ : state) {
    if (mode != 2) cholesky->factorize(p.values.data());
    if (mode != 1) {
      x = p.rhs;
      cholesky->solve(x);
    }
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["n"] = p.n;
  state.counters["lnz"] = static_cast<double>(cholesky->factor_nonzeros());
  if (auto* ours = dynamic_cast<BlockCholesky*>(cholesky.get())) {
    state.counters["supernodes"] = ours->supernode_count();
  }
}

void print_speedups(const unfurl::bench::MedianTimeReporter& reporter) {
  const auto& times = reporter.times();
  std::printf("\nspeed-up vs cholmod (real time, median when repeated):\n");
  for (const auto& [name, time] : times) {
    const auto colon = name.find(':'), slash = name.find('/');
    const std::string reference_name = name.substr(0, colon + 1) + "cholmod" + name.substr(slash);
    const auto reference = times.find(reference_name);
    if (reference == times.end()) continue;
    std::printf("  %-32s %9.1f us  %5.2fx\n", name.c_str(), time, reference->second / time);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const char* modes[] = {"factorize+solve:", "factorize:", "solve:"};
  for (int mode = 0; mode < 3; ++mode) {
    for (const char* name : {"cholmod", "eigen", "supernodal", "supernodal_relaxed",
                             "supernodal_light", "supernodal_scalar", "supernodal_norefine"}) {
      if (mode > 0 && std::string(name).find('_') != std::string::npos) continue;
      benchmark::RegisterBenchmark((std::string(modes[mode]) + name).c_str(),
                                   [name, mode](benchmark::State& s) { run(s, name, mode); })
          ->Arg(0)
          ->Arg(1)
          ->Unit(benchmark::kMicrosecond);
    }
  }
  unfurl::bench::MedianTimeReporter reporter;
  return unfurl::bench::run_benchmarks(argc, argv, reporter, print_speedups);
}
