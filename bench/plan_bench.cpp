// Cost of the regrasp planner (§VI) on the t-shirt of garments/test/tshirt_m.yaml at the paper's
// size (~300 triangles): Algorithm 2 for every vertex of one configuration (our x-sorted slab
// search against the literal N² loop, as a ratio), and whole plans from the sleeve cuffs to the
// shoulders (the desired pair), with the reach checks (cold: a new planner each time, so every
// graspable set and reach cell is computed; warm: the same planner again) and without them (the
// paper's planner).
//
//   build/bench/plan_bench [--triangles=300] [benchmark flags]
//
// The t-shirt's pair table (every pair solved, ~11k solves, about a minute on two threads) is
// cached in build/bench/plan_bench_tshirt_m_<triangles>.pairs (table_file.hpp: rejected and
// recomputed when the mesh changes). Needs UNFURL_SOURCE_DIR (default: the working directory).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "median_reporter.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/garment/garment_mesh.hpp"
#include "unfurl/garment/garment_spec.hpp"
#include "unfurl/garment/geodesic.hpp"
#include "unfurl/plan/graspable.hpp"
#include "unfurl/plan/regrasp_planner.hpp"
#include "unfurl/sim/cloth_model.hpp"
#include "unfurl/sim/table_file.hpp"
#include "unfurl/sim/tables.hpp"

namespace {

using namespace unfurl;

int g_triangles = 300;

template <class T>
T require(Result<T> result, const char* what) {
  if (!result) {
    std::fprintf(stderr, "plan_bench: %s: %s\n", what, result.error().message.c_str());
    std::exit(1);
  }
  return std::move(result).value();
}

std::string source_dir() {
  const char* dir = std::getenv("UNFURL_SOURCE_DIR");
  return dir ? dir : ".";
}

struct Shirt {
  garment::GarmentMesh garment;
  Eigen::MatrixXd geodesic_m;
  sim::PairTable pairs;
  robot::RobotModel robot;
  plan::PlannerConfig config;
  plan::GraspState start;
  std::array<int, 2> desired{};
  Eigen::Matrix3Xd start_hang;

  Shirt() {
    const auto spec =
        require(garment::load_garment(source_dir() + "/garments/test/tshirt_m.yaml"), "t-shirt");
    garment = require(garment::build_garment_mesh_near(spec, g_triangles), "mesh");
    ThreadPool pool(2);
    geodesic_m = require(garment::geodesic_distances(garment.mesh, &pool), "geodesics");
    const auto model = require(sim::ClothModel::create(garment.mesh, 1.03, spec.id), "model");
    const std::string cache =
        "build/bench/plan_bench_tshirt_m_" + std::to_string(g_triangles) + ".pairs";
    if (auto cached = sim::read_pair_table(cache, model); cached) {
      pairs = std::move(cached).value();
    } else {
      std::fprintf(stderr, "plan_bench: computing the pair table of %d vertices (%s)\n",
                   model.vertex_count(), cached.error().message.c_str());
      const auto t0 = std::chrono::steady_clock::now();
      const auto factory = sim::ipm_solver_factory();
      const auto hanging = sim::compute_hanging_table(pool, model, factory);
      pairs = sim::compute_pair_table(pool, model, factory, hanging,
                                      [&](int i, int j) { return geodesic_m(i, j); }, {0, 1});
      std::fprintf(stderr, "plan_bench: pair table in %.1f s\n",
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (auto written = sim::write_pair_table(cache, model, pairs); !written) {
        std::fprintf(stderr, "plan_bench: not cached: %s\n", written.error().message.c_str());
      }
    }
    robot = require(robot::load_robot_model(source_dir() + "/firmware-config/pr2.yaml"), "robot");
    config = require(plan::load_planner_config(source_dir() + "/firmware-config/planner.yaml"),
                     "planner config");
    start = {garment.landmarks.at("left_cuff"), garment.landmarks.at("right_cuff")};
    desired = garment.desired;
    const int i = std::min(start.left, start.right), j = std::max(start.left, start.right);
    for (const auto& r : pairs.records) {
      if (r.first == i && r.second == j && r.status == sim::SolveStatus::optimal) {
        start_hang = Eigen::Map<const Eigen::Matrix3Xf>(r.positions_m.data(), 3, pairs.vertex_count)
                         .cast<double>();
      }
    }
    if (start_hang.cols() == 0) {
      std::fprintf(stderr, "plan_bench: the cuff pair has no optimal hang\n");
      std::exit(1);
    }
    std::fprintf(stderr, "plan_bench: t-shirt with %d vertices, %d triangles\n",
                 garment.mesh.vertex_count(), garment.mesh.triangle_count());
  }
};

const Shirt& shirt() {
  static const Shirt cached;
  return cached;
}

void graspable_slab(benchmark::State& state) {
  const Shirt& s = shirt();
  plan::GraspabilityChecker checker(s.geodesic_m, s.config.graspable);
  for (auto _ : state) benchmark::DoNotOptimize(checker.graspable(s.start_hang).data());
  int count = 0;
  for (const auto flag : checker.graspable(s.start_hang)) count += flag;
  state.counters["graspable"] = count;
}

void graspable_literal(benchmark::State& state) {
  const Shirt& s = shirt();
  int count = 0;
  for (auto _ : state) {
    count = 0;
    for (int v = 0; v < s.start_hang.cols(); ++v) {
      count += plan::graspable_reference(s.geodesic_m, s.start_hang, v, s.config.graspable);
    }
    benchmark::DoNotOptimize(count);
  }
  state.counters["graspable"] = count;
}

void report(benchmark::State& state, const plan::PlanOutcome& outcome) {
  state.counters["steps"] = outcome.ok() ? double(outcome.plan->steps.size()) : -1;
  state.counters["expanded"] = double(outcome.states_expanded);
}

void plan_cold(benchmark::State& state, bool check_reach) {
  const Shirt& s = shirt();
  plan::PlannerConfig config = s.config;
  config.grasp.check_reach = check_reach;
  plan::PlanOutcome outcome;
  for (auto _ : state) {
    plan::RegraspPlanner planner(s.geodesic_m, s.pairs, s.robot, config);
    outcome = planner.plan(s.start, s.desired);
    benchmark::DoNotOptimize(outcome);
  }
  report(state, outcome);
}

void plan_warm(benchmark::State& state) {
  const Shirt& s = shirt();
  plan::RegraspPlanner planner(s.geodesic_m, s.pairs, s.robot, s.config);
  plan::PlanOutcome outcome = planner.plan(s.start, s.desired);
  for (auto _ : state) {
    outcome = planner.plan(s.start, s.desired);
    benchmark::DoNotOptimize(outcome);
  }
  report(state, outcome);
}

void print_ratios(const bench::MedianTimeReporter& reporter) {
  const auto& t = reporter.times();
  const auto at = [&](const char* name) {
    const auto it = t.find(name);
    return it == t.end() ? 0.0 : it->second;
  };
  if (at("graspable_slab") > 0) {
    std::printf("graspable, all vertices: literal Algorithm 2 / slab search = %.1fx\n",
                at("graspable_literal") / at("graspable_slab"));
  }
  if (at("plan_warm") > 0) {
    std::printf("plan cuffs -> shoulders: cold / warm = %.1fx, cold with reach / without = %.1fx\n",
                at("plan_cold_reach") / at("plan_warm"),
                at("plan_cold_reach") / at("plan_cold_no_reach"));
  }
  const Shirt& s = shirt();
  plan::RegraspPlanner planner(s.geodesic_m, s.pairs, s.robot, s.config);
  planner.set_vertex_names(s.garment.landmarks);
  const auto outcome = planner.plan(s.start, s.desired);
  if (!outcome.ok()) {
    std::printf("no plan: %s: %s\n", plan::to_string(outcome.reason), outcome.explanation.c_str());
    return;
  }
  std::printf("plan: %zu steps, %zu states expanded\n", outcome.plan->steps.size(),
              outcome.states_expanded);
  for (const auto& step : outcome.plan->steps) {
    std::printf("  (%d, %d) -> (%d, %d): left at (%.3f, %.3f), right at (%.3f, %.3f)\n",
                step.from.left, step.from.right, step.to.left, step.to.right,
                step.left.table_point_m.x(), step.left.table_point_m.y(),
                step.right.table_point_m.x(), step.right.table_point_m.y());
  }
}

}  // namespace

BENCHMARK(graspable_slab)->Unit(benchmark::kMicrosecond);
BENCHMARK(graspable_literal)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(plan_cold, reach, true)->Name("plan_cold_reach")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(plan_cold, no_reach, false)
    ->Name("plan_cold_no_reach")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(plan_warm)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  for (int k = 1; k < argc; ++k) {
    if (std::strncmp(argv[k], "--triangles=", 12) == 0) {
      g_triangles = std::atoi(argv[k] + 12);
      for (int m = k; m + 1 < argc; ++m) argv[m] = argv[m + 1];
      --argc;
      --k;
    }
  }
  if (g_triangles < 20) {
    std::fprintf(stderr, "plan_bench: --triangles must be at least 20\n");
    return 2;
  }
  shirt();  // the table before any timing
  unfurl::bench::MedianTimeReporter reporter;
  return unfurl::bench::run_benchmarks(argc, argv, reporter, print_ratios);
}
