// DTW throughput of issue #4 §5 (target ≥ 1 G cells/s per core without early abandoning): the
// row-strip float kernels (and the scalar float one) against the plain row-by-row double DTW
// (dtw_reference.hpp) in the same run, one thread, on garment-like contours of M points; and
// best_match over 32 candidates with and without early abandoning (effective rate = 32·M² cells /
// time).
//
//   build/bench/dtw_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only]
//
// Names are what:variant/M. The ratios at the end compare cells/s with reference:double at the
// same M (median when repeated).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "unfurl/align/dtw.hpp"
#include "unfurl/align/dtw_reference.hpp"
// The Makefile links one object per benchmark: take the tests' contour generator as a header.
#include "../tests/align/test_contours.hpp"

namespace {

using namespace unfurl::align;

constexpr int kCandidates = 32;

struct Problem {
  ContourFeatures observed;
  std::vector<ContourFeatures> candidates;  // predicted contours, in a seeded random order
};

const Problem& problem(int m) {
  static std::map<int, Problem> cache;
  auto [it, fresh] = cache.try_emplace(m);
  if (fresh) {
    // Candidates: predicted silhouettes of different grasp states and articles — outlines of
    // random width, depth and corner sharpness, slightly bent. Observed: one of them (index 20)
    // bent by a further 6 px, with 1 px jitter.
    namespace t = unfurl::align::testing;
    std::mt19937 rng(2024);
    std::uniform_real_distribution<double> half_width(100, 200), depth(250, 550),
        roundness(0.3, 0.9), warp(-15, 15);
    std::vector<t::Outline> outlines;
    std::vector<double> warps;
    for (int k = 0; k < kCandidates; ++k) {
      outlines.push_back({half_width(rng), depth(rng), roundness(rng)});
      warps.push_back(warp(rng));
      it->second.candidates.push_back(
          compute_features(t::outline_contour(outlines.back(), m, warps.back())));
    }
    it->second.observed =
        compute_features(t::jittered(t::outline_contour(outlines[20], m, warps[20] + 6), 1.0, 1));
  }
  return it->second;
}

void set_rate(benchmark::State& state, double cells_per_iteration) {
  state.counters["cells/s"] =
      benchmark::Counter(cells_per_iteration, benchmark::Counter::kIsIterationInvariantRate);
}

void reference(benchmark::State& state) {
  const auto& p = problem(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    benchmark::DoNotOptimize(dtw_cost_reference(p.candidates[0], p.observed));
  }
  set_rate(state, double(p.candidates[0].point_count) * p.observed.point_count);
}

void kernel(benchmark::State& state, DtwKernel which, int band) {
  if (!dtw_kernel_supported(which)) {
    state.SkipWithError("kernel not supported by this CPU");
    return;
  }
  const auto& p = problem(static_cast<int>(state.range(0)));
  const int m = p.candidates[0].point_count, n = p.observed.point_count;
  DtwOptions options;
  options.kernel = which;
  options.band = band;
  DtwWorkspace workspace;
  for (auto _ : state) {
    benchmark::DoNotOptimize(dtw_cost(p.candidates[0], p.observed, options, &workspace));
  }
  // Cells actually evaluated (the band's), so that the rate is comparable.
  double cells = 0;
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) cells += dtw_cell_in_band(i, j, m, n, band);
  }
  set_rate(state, cells);
  state.counters["band_fraction"] = cells / (double(m) * n);
}

// All candidates against the observed contour. Effective rate: every candidate's full matrix
// counted, whether or not it was abandoned.
void match(benchmark::State& state, bool abandon) {
  const auto& p = problem(static_cast<int>(state.range(0)));
  DtwWorkspace workspace;
  BestMatch best;
  for (auto _ : state) {
    if (abandon) {
      best = best_match(p.observed, p.candidates, {}, &workspace);
    } else {
      best = {};
      for (size_t k = 0; k < p.candidates.size(); ++k) {
        const double cost = dtw_cost(p.candidates[k], p.observed, {}, &workspace);
        if (cost < best.cost) best = {static_cast<int>(k), cost};
      }
    }
    benchmark::DoNotOptimize(best);
  }
  double cells = 0;
  for (const auto& c : p.candidates) cells += double(c.point_count) * p.observed.point_count;
  set_rate(state, cells);
  state.counters["winner"] = best.index;
}

// Keeps cells/s per benchmark (median when repeated) to print the ratios at the end.
class Reporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& run : runs) {
      if (run.error_occurred) continue;
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name != "median") continue;
      const auto rate = run.counters.find("cells/s");
      if (rate == run.counters.end()) continue;
      rates_[run.run_name.function_name + "/" + run.run_name.args] = rate->second.value;
      const auto winner = run.counters.find("winner");
      if (winner != run.counters.end()) winners_[run.run_name.function_name] = winner->second;
    }
  }
  void print_ratios() const {
    std::printf("\nDTW cells/s (one thread, M×M) and ratio to reference:double at the same M:\n");
    for (const auto& [name, rate] : rates_) {
      const auto slash = name.find('/');
      const auto reference = rates_.find("reference:double" + name.substr(slash));
      if (reference == rates_.end()) continue;
      std::printf("  %-36s %7.3f G cells/s  %5.2fx\n", name.c_str(), rate / 1e9,
                  rate / reference->second);
    }
    for (const auto& [name, rate] : rates_) {
      if (name.rfind("best_match_32:abandoning", 0) != 0) continue;
      const std::string args = name.substr(name.find('/'));
      const auto full = rates_.find("best_match_32:full" + args);
      if (full == rates_.end()) continue;
      std::printf("  early abandoning over %d candidates%s: %.2fx the full scan\n", kCandidates,
                  args.c_str(), rate / full->second);
    }
    std::printf("  best_match_32 winners: abandoning %g, full %g (%s)\n",
                value(winners_, "best_match_32:abandoning"), value(winners_, "best_match_32:full"),
                value(winners_, "best_match_32:abandoning") == value(winners_, "best_match_32:full")
                    ? "same"
                    : "DIFFERENT");
    std::printf("  best kernel on this CPU: %s\n",
                dtw_kernel_supported(DtwKernel::avx512) ? "avx512" : "avx2");
  }

 private:
  static double value(const std::map<std::string, double>& map, const std::string& key) {
    const auto it = map.find(key);
    return it == map.end() ? -1 : it->second;
  }
  std::map<std::string, double> rates_;
  std::map<std::string, double> winners_;
};

}  // namespace

int main(int argc, char** argv) {
  const std::vector<int64_t> sizes = {256, 512};
  auto add = [&](const std::string& name, auto fn) {
    auto* b = benchmark::RegisterBenchmark(name.c_str(), fn);
    for (int64_t m : sizes) b->Arg(m);
    b->Unit(benchmark::kMicrosecond);
  };
  add("reference:double", reference);
  for (DtwKernel which : {DtwKernel::scalar, DtwKernel::avx2, DtwKernel::avx512}) {
    add(std::string("kernel:") + to_string(which),
        [which](benchmark::State& s) { kernel(s, which, -1); });
  }
  add("band25:best", [](benchmark::State& s) { kernel(s, DtwKernel::best, 25); });
  add("best_match_32:full", [](benchmark::State& s) { match(s, false); });
  add("best_match_32:abandoning", [](benchmark::State& s) { match(s, true); });
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  // What abandoning has to work with: how far the losers' costs lie above the winner's.
  for (int64_t m : sizes) {
    const auto& p = problem(static_cast<int>(m));
    std::vector<double> costs;
    for (const auto& c : p.candidates) costs.push_back(dtw_cost(c, p.observed));
    std::sort(costs.begin(), costs.end());
    std::printf("  M = %ld: candidate costs / best: 2nd %.2f, median %.2f, max %.2f\n", long(m),
                costs[1] / costs[0], costs[costs.size() / 2] / costs[0], costs.back() / costs[0]);
  }
  benchmark::Shutdown();
  return 0;
}
