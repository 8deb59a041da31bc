// Benchmarks here print ratios against a reference measured in the same run (README). This
// reporter keeps each benchmark's real time — the median when repeated — for that comparison.
#pragma once

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

namespace unfurl::bench {

class MedianTimeReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& run : runs) {
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name != "median") continue;
      const std::string& args = run.run_name.args;
      times_[run.run_name.function_name + (args.empty() ? "" : "/" + args)] =
          run.GetAdjustedRealTime();
    }
  }
  // Real time per benchmark, keyed "function" or "function/args", in the benchmarks' unit.
  const std::map<std::string, double>& times() const { return times_; }

 private:
  std::map<std::string, double> times_;
};

// Initialize, run with `reporter`, call `print_ratios(reporter)`, shut down; the main() of every
// ratio-printing benchmark.
template <class PrintRatios>
int run_benchmarks(int argc, char** argv, MedianTimeReporter& reporter, PrintRatios print_ratios) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  print_ratios(reporter);
  benchmark::Shutdown();
  return 0;
}

}  // namespace unfurl::bench
