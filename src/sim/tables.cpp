#include "unfurl/sim/tables.hpp"

#include <atomic>
#include <charconv>

#include "unfurl/core/strings.hpp"
#include "unfurl/sim/ipm_solver.hpp"

namespace unfurl::sim {

SolverFactory ipm_solver_factory() {
  return [](const ClothModel& model) { return std::make_unique<IpmSolver>(model); };
}

Result<Shard> parse_shard(const std::string& text) {
  const auto parts = split(text, '/');
  Shard shard;
  auto parse = [](const std::string& s, int& out) {
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && ptr == s.data() + s.size();
  };
  if (parts.size() != 2 || !parse(parts[0], shard.index) || !parse(parts[1], shard.count) ||
      shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    return Error{cat("--shard: expected K/N with 0 <= K < N, got '", text, "'")};
  }
  return shard;
}

size_t pair_count(int vertex_count) {
  return size_t(vertex_count) * size_t(vertex_count - 1) / 2;
}

void run_batch(ThreadPool& pool, const ClothModel& model, const SolverFactory& make_solver,
               size_t n, const std::function<void(size_t, Solver&)>& body) {
  std::vector<std::unique_ptr<Solver>> solvers(pool.size());
  for (auto& solver : solvers) solver = make_solver(model);
  pool.parallel_for(n, [&](size_t i, size_t worker) { body(i, *solvers[worker]); });
}

HangingTable compute_hanging_table(ThreadPool& pool, const ClothModel& model,
                                   const SolverFactory& make_solver) {
  const int n = model.vertex_count();
  HangingTable table;
  table.vertex_count = n;
  table.depth_m.assign(size_t(n) * n, 0.f);
  table.height_m.assign(n, 0.f);
  table.status.assign(n, static_cast<uint8_t>(SolveStatus::numerical_failure));
  run_batch(pool, model, make_solver, n, [&](size_t i, Solver& solver) {
    const SimResult r = solver.solve({{static_cast<int>(i), Eigen::Vector3d::Zero()}});
    table.status[i] = static_cast<uint8_t>(r.status);
    if (!r.optimal()) return;
    float deepest = 0;
    for (int j = 0; j < n; ++j) {
      const float depth = static_cast<float>(std::max(0.0, -r.positions_m(2, j)));
      table.depth_m[i * n + j] = depth;
      deepest = std::max(deepest, depth);
    }
    table.height_m[i] = deepest;
  });
  return table;
}

PairTable compute_pair_table(ThreadPool& pool, const ClothModel& model,
                             const SolverFactory& make_solver, const HangingTable& hanging,
                             const std::function<double(int, int)>& geodesic_m, Shard shard,
                             const std::function<void(size_t, size_t)>& progress) {
  const int n = model.vertex_count();
  PairTable table;
  table.vertex_count = n;
  table.shard_index = shard.index;
  table.shard_count = shard.count;
  size_t number = 0;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j, ++number) {
      if (number % shard.count != size_t(shard.index)) continue;
      PairRecord record;
      record.first = i;
      record.second = j;
      table.records.push_back(std::move(record));
    }
  }
  std::atomic<size_t> done{0};
  run_batch(pool, model, make_solver, table.records.size(), [&](size_t k, Solver& solver) {
    PairRecord& record = table.records[k];
    const double reach = 0.95 * model.sigma() * geodesic_m(record.first, record.second);
    double separation = std::min<double>(
        std::max(hanging.height_m[record.first], hanging.height_m[record.second]), reach);
    for (int attempt = 0;; ++attempt) {
      PairRecord solved = simulate_pair(solver, record.first, record.second, separation);
      if (solved.status != SolveStatus::infeasible || attempt == 6) {
        record = std::move(solved);
        break;
      }
      separation *= 0.8;
    }
    const size_t finished = ++done;
    if (progress) progress(finished, table.records.size());
  });
  return table;
}

PairRecord simulate_pair(Solver& solver, int first, int second, double separation_m) {
  const SimResult result = solver.solve({{first, Eigen::Vector3d(0, separation_m / 2, 0)},
                                         {second, Eigen::Vector3d(0, -separation_m / 2, 0)}});
  PairRecord record;
  record.first = first;
  record.second = second;
  record.separation_m = static_cast<float>(separation_m);
  record.status = result.status;
  if (result.optimal()) {
    record.positions_m.assign(result.positions_m.data(),
                              result.positions_m.data() + result.positions_m.size());
  }
  return record;
}

}  // namespace unfurl::sim
