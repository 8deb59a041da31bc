// Cost of the robot module's queries, for budgeting the planner's reach-aware edges (one reach
// check per candidate grasp point and arm): IK alone, a full reach check (IK over seeds +
// capsule contacts), an unreachable pose beyond the reach bound (refused at once), one within it
// (every seed descends until it stalls, then the limit-free pass), and single contact queries. Each
// is reported per call and as a multiple of the IK-alone time of the same run.
//
//   build/bench/reach_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only]
//
// Targets: a seeded grid of table grasps from above in front of the left arm (x 0.45-0.65 m,
// y 0.0-0.3 m, 5 mm above the table top) from firmware-config/pr2.yaml, which is looked up in
// UNFURL_SOURCE_DIR (default: the working directory).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "unfurl/robot/collision.hpp"
#include "unfurl/robot/ik.hpp"
#include "unfurl/robot/reach.hpp"

#include "median_reporter.hpp"

namespace {

using namespace unfurl::robot;

const RobotModel& model() {
  static const RobotModel loaded = [] {
    const char* dir = std::getenv("UNFURL_SOURCE_DIR");
    auto result = load_robot_model(std::string(dir ? dir : ".") + "/firmware-config/pr2.yaml");
    if (!result) {
      std::fprintf(stderr, "reach_bench: %s\n", result.error().message.c_str());
      std::exit(1);
    }
    return std::move(result).value();
  }();
  return loaded;
}

const std::vector<Eigen::Isometry3d>& table_targets() {
  static const std::vector<Eigen::Isometry3d> targets = [] {
    std::vector<Eigen::Isometry3d> out;
    const double z = model().table_top_z_m() + 0.005;
    for (double x = 0.45; x <= 0.651; x += 0.05) {
      for (double y = 0.0; y <= 0.301; y += 0.1) {
        out.push_back(grasp_pose_from_above({x, y, z}, 0.0));
      }
    }
    return out;
  }();
  return targets;
}

void ik_alone(benchmark::State& state) {
  std::size_t i = 0, solved = 0;
  for (auto _ : state) {
    auto q = solve_ik(model(), Side::left, table_targets()[i++ % table_targets().size()]);
    solved += q.ok();
    benchmark::DoNotOptimize(q);
  }
  state.counters["solved"] = static_cast<double>(solved) / static_cast<double>(i);
}

void reach_check(benchmark::State& state) {
  std::size_t i = 0, reachable = 0;
  for (auto _ : state) {
    const ReachAnswer answer =
        check_reach(model(), Side::left, table_targets()[i++ % table_targets().size()], nullptr);
    reachable += answer.reachable;
    benchmark::DoNotOptimize(answer);
  }
  state.counters["reachable"] = static_cast<double>(reachable) / static_cast<double>(i);
}

void reach_check_unreachable(benchmark::State& state) {
  const Eigen::Isometry3d target = grasp_pose_sideways({2.6, 0.2, 1.0}, Side::left);
  for (auto _ : state) {
    benchmark::DoNotOptimize(check_reach(model(), Side::left, target, nullptr));
  }
}

// Within the links' reach bound but not reachable (pointing back at the robot from 0.95 m ahead
// of the shoulder): every seed descends until it stalls, then the limit-free pass does too.
void reach_check_no_solution(benchmark::State& state) {
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.linear() << 0, 0, -1, 0, 1, 0, 1, 0, 0;
  target.translation() = model().shoulder_position(Side::left) + Eigen::Vector3d(0.95, 0, 0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(check_reach(model(), Side::left, target, nullptr));
  }
}

void contact_capsule_box(benchmark::State& state) {
  const Capsule capsule{0.045, {0.5, 0.1, 0.9}, {0.5, 0.1, 0.75}};
  for (auto _ : state) benchmark::DoNotOptimize(capsule_box_contact(capsule, model().table));
}

void contact_capsule_capsule(benchmark::State& state) {
  const Capsule a{0.055, {0.3, 0.2, 1.0}, {0.5, 0.1, 1.0}};
  const Capsule b{0.055, {0.3, -0.2, 1.05}, {0.5, 0.05, 1.0}};
  for (auto _ : state) benchmark::DoNotOptimize(capsule_capsule_contact(a, b));
}

void print_ratios(const unfurl::bench::MedianTimeReporter& reporter) {
  const auto& times = reporter.times();
  const auto reference = times.find("ik_alone");
  if (reference == times.end()) return;
  std::printf("\ncost relative to ik_alone (real time, median when repeated):\n");
  for (const auto& [name, time] : times) {
    std::printf("  %-26s %9.2f us  %6.2fx\n", name.c_str(), time, time / reference->second);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::RegisterBenchmark("ik_alone", ik_alone)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("reach_check", reach_check)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("reach_check_unreachable", reach_check_unreachable)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("reach_check_no_solution", reach_check_no_solution)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("contact_capsule_box", contact_capsule_box)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("contact_capsule_capsule", contact_capsule_capsule)
      ->Unit(benchmark::kMicrosecond);
  unfurl::bench::MedianTimeReporter reporter;
  return unfurl::bench::run_benchmarks(argc, argv, reporter, print_ratios);
}
