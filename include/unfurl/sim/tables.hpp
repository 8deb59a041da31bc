// Per-article simulation tables, computed on the solver pool.
//
// Hanging table (§IV-A, §IV-B): held by vertex i alone the optimum is a vertical line below i;
// depth_m(i, j) = z_i − z_j ≥ 0 is what the lowest-point transition softmax(λ·d_ij) and the
// height model h_sim(i) = max_j d_ij use.
//
// Pair table (§IV-C, §VI): every unordered pair {i, j}, i < j, held at equal height with the
// grippers `separation_m` apart along y (i at +sep/2, j at −sep/2, midpoint at the origin).
// Separation rule: the hanging height of the pair's taller hang, max(h_i, h_j) — §IV spreads the
// grippers by the height measured while holding the first point, and for the pairs that
// lowest-point regrasps produce that is the longer hang — clipped to 0.95·σ·D_ij (D the geodesic
// distance, beyond which the cloth cannot reach) and shrunk by 0.8 until feasible (at most 6
// times; then the pair is recorded as infeasible).
//
// Sharding: pairs are numbered in (i, j) lexicographic order; shard K of N takes the pairs whose
// number is K mod N. Shards are disjoint, their union is the whole table, and the result of a
// pair does not depend on how the table was sharded.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "unfurl/core/thread_pool.hpp"
#include "unfurl/sim/solver.hpp"

namespace unfurl::sim {

using SolverFactory = std::function<std::unique_ptr<Solver>(const ClothModel&)>;
SolverFactory ipm_solver_factory();

struct HangingTable {
  int vertex_count = 0;
  std::vector<float> depth_m;   // vertex_count², row i: hanging from i
  std::vector<float> height_m;  // h_sim(i) = max_j depth(i, j)
  std::vector<uint8_t> status;  // SolveStatus per i
  float depth(int held, int other) const { return depth_m[size_t(held) * vertex_count + other]; }
};

struct PairRecord {
  int first = 0, second = 0;  // first < second
  float separation_m = 0;
  SolveStatus status = SolveStatus::numerical_failure;
  std::vector<float> positions_m;  // 3 × vertex_count, vertex-major; empty unless optimal
};

struct PairTable {
  int vertex_count = 0;
  int shard_index = 0, shard_count = 1;
  std::vector<PairRecord> records;
};

struct Shard {
  int index = 0, count = 1;
};
// Parses "K/N" with 0 ≤ K < N.
Result<Shard> parse_shard(const std::string& text);

// Runs body(i, solver) for i in [0, n) on the pool, one solver per worker.
void run_batch(ThreadPool& pool, const ClothModel& model, const SolverFactory& make_solver,
               size_t n, const std::function<void(size_t, Solver&)>& body);

HangingTable compute_hanging_table(ThreadPool& pool, const ClothModel& model,
                                   const SolverFactory& make_solver);

// One pair's two-point hang `separation_m` apart as a record (`first` at +y, `second` at −y, at
// equal height; kept in the order given): its positions when optimal.
PairRecord simulate_pair(Solver& solver, int first, int second, double separation_m);

// `geodesic_m(i, j)`: exact surface distance, used to clip the separation. `progress` is called
// from the pool's workers (it must be thread-safe).
PairTable compute_pair_table(ThreadPool& pool, const ClothModel& model,
                             const SolverFactory& make_solver, const HangingTable& hanging,
                             const std::function<double(int, int)>& geodesic_m, Shard shard,
                             const std::function<void(size_t done, size_t total)>& progress = {});

size_t pair_count(int vertex_count);

}  // namespace unfurl::sim
