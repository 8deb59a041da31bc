// A RunSteps double for the state machine's tests: each step takes step_ms (checking in and
// looking at stop_requested every millisecond, like a motion that can be finished early), may be
// told to fail, and records the calls it got.
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "unfurl/daemon/run_steps.hpp"

namespace unfurl::daemon::testing {

class FakeRunSteps : public RunSteps {
 public:
  int step_ms = 2;
  int confident_after_regrasps = 2;  // the regrasp with this index + 1 reports confident
  int goal_after_steps = 2;
  std::string fail_in;                        // name of the call that fails ("plan", ...)
  int fail_times = -1;                        // fail_in fails this many times (-1: every time)
  std::string start_over_refusal;             // start_over's error; empty: it starts over
  StartFrom start_from = StartFrom::pick_up;  // where start_over says the next attempt starts
  std::atomic<bool> block{false};             // a step blocks (ignoring cancel) while this is set
  std::atomic<bool> in_step{false};           // a step is running right now

  std::vector<std::string> calls() const {
    std::lock_guard lock(mutex_);
    return calls_;
  }
  int count(const std::string& name) const {
    int n = 0;
    for (const auto& c : calls()) n += c == name;
    return n;
  }

  Status begin(const RunRequest& request, StepContext&) override {
    note("begin");
    request_ = request;
    return {};
  }
  Result<StepReport> pick_up(StepContext& ctx) override { return work("pick_up", ctx); }
  Result<StepReport> lowest_point_regrasp(StepContext& ctx, int index) override {
    auto r = work("lowest_point_regrasp", ctx);
    if (r) r->confident = index + 1 >= confident_after_regrasps;
    return r;
  }
  Result<StepReport> measure_height(StepContext& ctx) override {
    return work("measure_height", ctx);
  }
  Result<StepReport> two_point_view(StepContext& ctx) override {
    return work("two_point_view", ctx);
  }
  Result<StepReport> identify(StepContext& ctx) override {
    auto r = work("identify", ctx);
    if (r) {
      r->confident = true;
      r->belief = {{"top", {{{"article", "tshirt_m"}, {"p", 0.9}}}}};
    }
    return r;
  }
  Result<StepReport> plan(StepContext& ctx) override {
    auto r = work("plan", ctx);
    if (r) r->observation = {{"steps", goal_after_steps}};
    return r;
  }
  Result<StepReport> reconfigure_step(StepContext& ctx, int index) override {
    auto r = work("reconfigure_step", ctx);
    if (r) r->goal_reached = index + 1 >= goal_after_steps;
    return r;
  }
  Result<StartFrom> start_over(StepContext&) override {
    note("start_over");
    if (!start_over_refusal.empty()) return Error{start_over_refusal};
    return start_from;
  }
  Status park(StepContext&) override {
    note("park");
    return {};
  }
  nlohmann::json belief(int top) const override { return {{"top", top}}; }
  nlohmann::json plan_summary() const override { return nullptr; }

 private:
  void note(const std::string& name) {
    std::lock_guard lock(mutex_);
    calls_.push_back(name);
  }
  Result<StepReport> work(const std::string& name, StepContext& ctx) {
    note(name);
    in_step = true;
    for (int ms = 0; ms < step_ms || block.load(); ++ms) {
      if (ctx.stop_requested() && !block.load()) break;  // the motion finishes early
      ctx.check_in();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    in_step = false;
    if (name == fail_in && fail_times != 0) {
      if (fail_times > 0) --fail_times;
      return Error{name + " went wrong"};
    }
    StepReport report;
    report.summary = name + " done";
    report.observation = {{"what", name}};
    return report;
  }

  mutable std::mutex mutex_;
  std::vector<std::string> calls_;
  RunRequest request_;
};

}  // namespace unfurl::daemon::testing
