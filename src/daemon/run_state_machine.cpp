#include "unfurl/daemon/run_state_machine.hpp"

#include <chrono>
#include <cstdio>

#include "unfurl/core/log.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::daemon {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

const char* to_string(RunState state) {
  switch (state) {
    case RunState::idle:
      return "Idle";
    case RunState::pick_up:
      return "PickUp";
    case RunState::lowest_point_regrasp:
      return "LowestPointRegrasp";
    case RunState::measure_height:
      return "MeasureHeight";
    case RunState::two_point_view:
      return "TwoPointView";
    case RunState::identify:
      return "Identify";
    case RunState::plan:
      return "Plan";
    case RunState::reconfigure:
      return "Reconfigure";
    case RunState::done:
      return "Done";
    case RunState::failed:
      return "Failed";
  }
  return "?";
}

std::string RunStatus::line() const {
  char elapsed[48];
  std::snprintf(elapsed, sizeof elapsed, "%.1f s", run_elapsed_s);
  if (attempt > 1) {
    std::snprintf(elapsed, sizeof elapsed, "%.1f s, attempt %d", run_elapsed_s, attempt);
  }
  switch (state) {
    case RunState::idle:
      if (run_id.empty()) return estop_latched ? "idle, e-stop latched" : "idle, no run yet";
      return cat("idle; ", run_id, " ended ", result, reason.empty() ? "" : ": ", reason,
                 estop_latched ? " (e-stop latched)" : "");
    case RunState::lowest_point_regrasp:
      return cat(run_id, ": LowestPointRegrasp ", regrasps + 1, " (", elapsed, ")");
    case RunState::reconfigure:
      return cat(run_id, ": Reconfigure step ", reconfigure_steps + 1, " (", elapsed, ")");
    case RunState::failed:
      return cat(run_id, ": Failed: ", reason, " (", elapsed, ")");
    default:
      return cat(run_id, ": ", to_string(state), " (", elapsed, ")");
  }
}

json RunStatus::to_json() const {
  json out = {{"state", to_string(state)},
              {"run", run_id.empty() ? json(nullptr) : json(run_id)},
              {"regrasps", regrasps},
              {"reconfigure_steps", reconfigure_steps},
              {"attempt", attempt},
              {"run_elapsed_s", run_elapsed_s},
              {"state_elapsed_s", state_elapsed_s},
              {"last_step", last_summary},
              {"estop_latched", estop_latched},
              {"line", line()}};
  if (!result.empty()) out["last_result"] = {{"result", result}, {"reason", reason}};
  return out;
}

class RunStateMachine::Context final : public StepContext {
 public:
  explicit Context(RunStateMachine& machine) : machine_(machine) {}
  ThreadPool& solver_pool() override { return machine_.pool_; }
  bool stop_requested() const override { return machine_.stop_requested_.load(); }
  bool estopped() const override { return machine_.estopped_.load(); }
  void check_in() override {
    if (machine_.heartbeat_) machine_.heartbeat_();
  }
  void progress(const std::string& line) override {
    log::info(line);
    if (machine_.progress_sink_) machine_.progress_sink_(line);
  }
  std::string pictures_dir() const override {
    std::lock_guard lock(machine_.mutex_);
    if (machine_.status_.run_id.empty()) return {};
    return machine_.store_.runs_dir() + "/" + machine_.status_.run_id;
  }

 private:
  RunStateMachine& machine_;
};

RunStateMachine::RunStateMachine(RunSteps& steps, ThreadPool& solver_pool, RunStore& store,
                                 RunPolicy policy, EStop hardware_estop)
    : steps_(steps),
      pool_(solver_pool),
      store_(store),
      policy_(policy),
      hardware_estop_(std::move(hardware_estop)) {}

RunStateMachine::~RunStateMachine() {
  stop();
}

void RunStateMachine::set_observer(Observer observer) {
  observer_ = std::move(observer);
}
void RunStateMachine::set_heartbeat(std::function<void()> heartbeat) {
  heartbeat_ = std::move(heartbeat);
}
void RunStateMachine::set_progress_sink(std::function<void(const std::string&)> sink) {
  progress_sink_ = std::move(sink);
}

Status RunStateMachine::start() {
  if (thread_.joinable()) return Error{"run state machine: already started"};
  shutting_down_ = false;
  thread_ = std::thread([this] { thread_main(); });
  return {};
}

void RunStateMachine::stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    shutting_down_ = true;
    if (running_run_ && stop_reason_.empty()) stop_reason_ = "daemon stopping";
    stop_requested_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

Result<std::string> RunStateMachine::request_start(RunRequest request) {
  std::lock_guard lock(mutex_);
  if (!thread_.joinable() || shutting_down_) return Error{"the run thread is not running"};
  if (pending_) return Error{"busy: a run is starting; cancel it first"};
  if (running_run_) {
    return Error{cat("busy: ", status_.run_id, " is in progress (", to_string(status_.state),
                     "); cancel it first")};
  }
  pending_ = std::move(request);
  changed_.notify_all();
  return std::string("accepted");
}

Result<bool> RunStateMachine::request_cancel(const std::string& who) {
  std::lock_guard lock(mutex_);
  if (!running_run_ && !pending_) return false;
  if (pending_ && !running_run_) {
    pending_.reset();
    changed_.notify_all();
    return true;
  }
  if (stop_reason_.empty()) stop_reason_ = cat("cancelled by ", who);
  stop_requested_ = true;
  log::notice(cat(status_.run_id, ": cancel requested by ", who,
                  "; finishing the current motion, then parking"));
  return true;
}

Status RunStateMachine::estop(const std::string& who) {
  // The frame first, before any lock or bookkeeping: nothing may delay it.
  const Status sent = hardware_estop_ ? hardware_estop_() : Status{};
  {
    std::lock_guard lock(mutex_);
    estopped_ = true;
    stop_requested_ = true;
    status_.estop_latched = true;
    stop_reason_ = cat("e-stop by ", who);
    pending_.reset();
  }
  log::warning(cat("e-stop by ", who,
                   sent ? "" : cat(": sending the frame failed: ", sent.error().message)));
  changed_.notify_all();
  if (observer_) observer_(status());
  return sent;
}

Status RunStateMachine::park_now() {
  {
    std::lock_guard lock(mutex_);
    if (running_run_ || pending_) return Error{"park: a run is in progress"};
  }
  Context ctx(*this);
  return steps_.park(ctx);
}

RunStatus RunStateMachine::status() const {
  std::lock_guard lock(mutex_);
  RunStatus out = status_;
  if (running_run_) {
    out.run_elapsed_s = seconds_since(run_started_);
    out.state_elapsed_s = seconds_since(state_started_);
  }
  return out;
}

bool RunStateMachine::busy() const {
  std::lock_guard lock(mutex_);
  return running_run_ || pending_.has_value();
}

bool RunStateMachine::wait_idle(int timeout_ms) const {
  std::unique_lock lock(mutex_);
  return changed_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                           [&] { return !running_run_ && !pending_; });
}

void RunStateMachine::enter(RunState state) {
  RunStatus snapshot;
  {
    std::lock_guard lock(mutex_);
    status_.state = state;
    state_started_ = Clock::now();
    snapshot = status_;
    snapshot.run_elapsed_s = seconds_since(run_started_);
  }
  log::info(snapshot.line());
  if (observer_) observer_(snapshot);
}

void RunStateMachine::thread_main() {
  while (true) {
    std::optional<RunRequest> request;
    {
      std::unique_lock lock(mutex_);
      changed_.wait_for(lock, std::chrono::milliseconds(policy_.idle_check_in_interval_ms),
                        [&] { return shutting_down_ || pending_.has_value(); });
      if (shutting_down_) return;
      if (pending_) {
        request = std::move(pending_);
        pending_.reset();
        running_run_ = true;
        stop_requested_ = false;
        estopped_ = false;
        stop_reason_.clear();
        status_ = RunStatus{};
        run_started_ = state_started_ = Clock::now();
      }
    }
    if (heartbeat_) heartbeat_();
    if (request) run_one(*request);
  }
}

void RunStateMachine::finish(RunRecord* record, const std::string& result,
                             const std::string& reason) {
  if (record) {
    if (auto s = record->end(result, reason); !s) log::error(s.error().message);
  }
  RunStatus snapshot;
  {
    std::lock_guard lock(mutex_);
    status_.result = result;
    status_.reason = reason;
    status_.state = RunState::idle;
    status_.run_elapsed_s = seconds_since(run_started_);
    running_run_ = false;
    snapshot = status_;
  }
  log::notice(cat(snapshot.run_id, ": ", result, reason.empty() ? "" : ": ", reason));
  changed_.notify_all();
  if (observer_) observer_(snapshot);
}

void RunStateMachine::run_one(const RunRequest& request) {
  Context ctx(*this);
  auto record = store_.begin({{"garments", request.garments_dir},
                              {"articles", request.articles},
                              {"requested_by", request.requested_by}});
  if (!record) {
    finish(nullptr, "failed", cat("cannot record the run: ", record.error().message));
    return;
  }
  {
    std::lock_guard lock(mutex_);
    status_.run_id = record->id();
    status_.estop_latched = false;
  }
  if (estop_reset_) {
    if (auto s = estop_reset_(); !s) {
      finish(&*record, "failed", cat("resetting the e-stop: ", s.error().message));
      return;
    }
  }
  auto stop_kind = [&]() -> std::optional<std::pair<std::string, std::string>> {
    if (!stop_requested_.load()) return std::nullopt;
    std::lock_guard lock(mutex_);
    return std::make_pair(std::string(estopped_.load() ? "estopped" : "cancelled"),
                          stop_reason_.empty() ? std::string("stopped") : stop_reason_);
  };
  // Ends the run after a cancel (park first) or an estop (no motion at all).
  bool stopped = false;
  auto end_stopped = [&]() {
    stopped = true;
    auto kind = stop_kind();
    {
      std::lock_guard lock(mutex_);
      status_.reason = kind->second;
    }
    enter(RunState::failed);
    if (kind->first == "cancelled") {
      Status parked = steps_.park(ctx);
      if (!parked) kind->second += cat("; parking failed: ", parked.error().message);
    }
    finish(&*record, kind->first, kind->second);
  };
  auto fail = [&](const std::string& reason) {
    {
      std::lock_guard lock(mutex_);
      status_.reason = reason;
    }
    enter(RunState::failed);
    std::string why = reason;
    if (!estopped_.load()) {
      Status parked = steps_.park(ctx);
      if (!parked) why += cat("; parking failed: ", parked.error().message);
    }
    finish(&*record, "failed", why);
  };
  // Why the attempt in progress ended without the goal (unless it was stopped).
  std::string failure;
  // Runs one step and records it; false when the attempt is over (failed or stopped).
  auto step = [&](RunState state, auto&& call, StepReport* out) -> bool {
    if (stop_kind()) {
      end_stopped();
      return false;
    }
    (void)record->append("state", {{"state", to_string(state)}});
    const auto started = Clock::now();
    Result<StepReport> report = call();
    const double took_s = seconds_since(started);
    if (stop_kind()) {
      end_stopped();
      return false;
    }
    if (!report) {
      (void)record->append("observation",
                           {{"state", to_string(state)}, {"error", report.error().message}});
      failure = cat(to_string(state), ": ", report.error().message);
      return false;
    }
    json observation = {
        {"state", to_string(state)}, {"summary", report->summary}, {"took_s", took_s}};
    if (!report->observation.is_null()) observation["observation"] = report->observation;
    (void)record->append(state == RunState::plan ? "plan" : "observation", observation);
    if (!report->belief.is_null()) (void)record->append("belief", report->belief);
    {
      std::lock_guard lock(mutex_);
      status_.last_summary = report->summary;
    }
    if (out) *out = std::move(*report);
    return true;
  };

  enter(RunState::pick_up);
  if (auto s = steps_.begin(request, ctx); !s) {
    fail(cat("loading the candidates: ", s.error().message));
    return;
  }
  // One attempt: PickUp … Reconfigure; true when the goal was reached. The first attempt's
  // PickUp was entered before begin() (loading the candidates is part of it). An attempt after
  // one that left the garment in a gripper starts at the regrasps (RunSteps::start_over).
  auto attempt = [&](int number, StartFrom from) -> bool {
    StepReport report;
    if (from == StartFrom::pick_up) {
      if (number > 1) enter(RunState::pick_up);
      if (!step(
              RunState::pick_up, [&] { return steps_.pick_up(ctx); }, &report))
        return false;
    }

    enter(RunState::lowest_point_regrasp);
    const int most = policy_.lowest_point_regrasps + policy_.max_extra_regrasps;
    for (int k = 0; k < most; ++k) {
      if (k > 0) {
        std::lock_guard lock(mutex_);
        status_.regrasps = k;
      }
      if (k > 0 && observer_) observer_(status());
      if (!step(
              RunState::lowest_point_regrasp, [&] { return steps_.lowest_point_regrasp(ctx, k); },
              &report)) {
        return false;
      }
      if (k + 1 >= policy_.lowest_point_regrasps && report.confident) break;
    }
    {
      std::lock_guard lock(mutex_);
      status_.regrasps = std::min(most, status_.regrasps + 1);
    }

    enter(RunState::measure_height);
    if (!step(
            RunState::measure_height, [&] { return steps_.measure_height(ctx); }, &report))
      return false;
    enter(RunState::two_point_view);
    if (!step(
            RunState::two_point_view, [&] { return steps_.two_point_view(ctx); }, &report))
      return false;
    enter(RunState::identify);
    if (!step(
            RunState::identify, [&] { return steps_.identify(ctx); }, &report))
      return false;
    if (!report.confident) {
      failure = cat("Identify: the belief is not confident enough to plan (", report.summary, ")");
      return false;
    }
    enter(RunState::plan);
    if (!step(
            RunState::plan, [&] { return steps_.plan(ctx); }, &report))
      return false;

    enter(RunState::reconfigure);
    for (int k = 0;; ++k) {
      if (k >= policy_.max_reconfigure_steps) {
        failure = cat("Reconfigure: the goal was not reached after ", k, " steps");
        return false;
      }
      {
        std::lock_guard lock(mutex_);
        status_.reconfigure_steps = k;
      }
      if (k > 0 && observer_) observer_(status());
      if (!step(
              RunState::reconfigure, [&] { return steps_.reconfigure_step(ctx, k); }, &report)) {
        return false;
      }
      if (report.goal_reached) {
        std::lock_guard lock(mutex_);
        status_.reconfigure_steps = k + 1;
        return true;
      }
    }
  };

  StartFrom from = StartFrom::pick_up;
  for (int k = 1;; ++k) {
    {
      std::lock_guard lock(mutex_);
      status_.attempt = k;
      status_.regrasps = 0;
      status_.reconfigure_steps = 0;
    }
    failure.clear();
    if (attempt(k, from)) break;
    if (stopped) return;  // end_stopped recorded it
    if (k >= policy_.max_attempts) {
      fail(policy_.max_attempts > 1
               ? cat(failure, " (attempt ", k, " of ", policy_.max_attempts, ")")
               : failure);
      return;
    }
    // A garment let go where it lies on the table can be picked up again from the start; one
    // still in a gripper is hung from it and identified afresh.
    auto next = steps_.start_over(ctx);
    if (!next) {
      fail(cat(failure, "; not started over: ", next.error().message));
      return;
    }
    from = *next;
    if (stop_kind()) {
      end_stopped();
      return;
    }
    (void)record->append("retry",
                         {{"attempt", k + 1}, {"after", failure}, {"from", to_string(from)}});
    log::notice(cat(status().run_id, ": ", failure, "; starting over from ",
                    from == StartFrom::pick_up ? "the pick-up" : "the lowest-point regrasps",
                    " (attempt ", k + 1, " of ", policy_.max_attempts, ")"));
  }
  enter(RunState::done);
  finish(&*record, "done", "");
}

}  // namespace unfurl::daemon
