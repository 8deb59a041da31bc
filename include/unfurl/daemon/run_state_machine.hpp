// The run: Idle → PickUp → LowestPointRegrasp (×k, more while the belief is not confident) →
// MeasureHeight → TwoPointView → Identify → Plan → Reconfigure (step by step) → Done |
// Failed(reason), then Idle again for the next start. One thread; the work of each state is a
// RunSteps call (run_steps.hpp), the solver pool is the daemon's and is passed in.
//
// cancel and estop are honoured in every state: estop() sends the hardware e-stop at once from
// the caller's thread (the control server), then the run ends after the current call returns,
// without moving; cancel() lets the current motion finish, then the arms are parked. Either way
// the run ends Failed with the reason ("cancelled by uid 1000 ...", "e-stop by ...").
//
// Example usage:
//   RunStateMachine machine(steps, pool, store, {}, [&] { return bus.estop(); });
//   machine.set_observer([&](const RunStatus& s) { notifier.status(s.line()); });
//   machine.start();
//   machine.request_start({"garments/test", {}, "uid 1000"});
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "unfurl/core/result.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/daemon/run_record.hpp"
#include "unfurl/daemon/run_steps.hpp"

namespace unfurl::daemon {

enum class RunState {
  idle,
  pick_up,
  lowest_point_regrasp,
  measure_height,
  two_point_view,
  identify,
  plan,
  reconfigure,
  done,
  failed,
};
// "Idle", "PickUp", "LowestPointRegrasp", ... as in the issue and the protocol.
const char* to_string(RunState state);

struct RunPolicy {
  int lowest_point_regrasps = 2;  // k, always done
  int max_extra_regrasps = 3;     // more while not confident, at most this many
  int max_reconfigure_steps = 8;  // a plan longer than this is refused
  // A run whose attempt fails starts over (RunSteps::start_over: from the pick-up where the
  // garment lies on the table, from the lowest-point regrasps where a gripper still holds it), up
  // to this many attempts in all.
  int max_attempts = 2;
  int idle_check_in_interval_ms = 500;  // the run thread's heartbeat while idle
};

struct RunStatus {
  RunState state = RunState::idle;
  std::string run_id;  // "" when no run has started
  int regrasps = 0;
  int reconfigure_steps = 0;
  int attempt = 0;  // from 1; more than one after a start over
  double run_elapsed_s = 0;
  double state_elapsed_s = 0;
  std::string last_summary;  // the last step's report summary
  std::string result;        // of the last finished run: done, failed, cancelled, estopped
  std::string reason;        // why it failed
  bool estop_latched = false;
  // One human line (systemd STATUS=): "run-000003: LowestPointRegrasp 2 (14.2 s)".
  std::string line() const;
  nlohmann::json to_json() const;
};

class RunStateMachine {
 public:
  using EStop = std::function<Status()>;
  using Observer = std::function<void(const RunStatus&)>;

  RunStateMachine(RunSteps& steps, ThreadPool& solver_pool, RunStore& store, RunPolicy policy,
                  EStop hardware_estop);
  ~RunStateMachine();  // estop-free stop: cancels a run in progress, joins
  RunStateMachine(const RunStateMachine&) = delete;
  RunStateMachine& operator=(const RunStateMachine&) = delete;

  // Called on every state change (on the run thread) and by progress lines; must be quick.
  void set_observer(Observer observer);
  // The run thread checks in through this (watchdog).
  void set_heartbeat(std::function<void()> heartbeat);
  // Called with each progress line of a step.
  void set_progress_sink(std::function<void(const std::string&)> sink);

  Status start();
  void stop();

  // Errors: a run is already in progress ("busy"), the machine is not started.
  Result<std::string> request_start(RunRequest request);
  // ok(false) when there is no run to cancel.
  Result<bool> request_cancel(const std::string& who);
  // Sends the hardware e-stop now (from this thread), then stops the run. The e-stop stays
  // latched until the next start resets it (the hardware reset is that start's first act).
  Status estop(const std::string& who);
  void set_estop_reset(std::function<Status()> reset) { estop_reset_ = std::move(reset); }

  // Parks the arms through the steps, outside any run (daemon start after an interrupted run).
  // Only while idle.
  Status park_now();

  RunStatus status() const;
  bool busy() const;
  // Waits until the machine is idle with no run pending (tests).
  bool wait_idle(int timeout_ms) const;

 private:
  class Context;
  void thread_main();
  void run_one(const RunRequest& request);
  void enter(RunState state);
  void finish(RunRecord* record, const std::string& result, const std::string& reason);

  RunSteps& steps_;
  ThreadPool& pool_;
  RunStore& store_;
  RunPolicy policy_;
  EStop hardware_estop_;
  std::function<Status()> estop_reset_;
  Observer observer_;
  std::function<void()> heartbeat_;
  std::function<void(const std::string&)> progress_sink_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  RunStatus status_;
  std::optional<RunRequest> pending_;
  std::string stop_reason_;
  std::chrono::steady_clock::time_point run_started_, state_started_;
  bool running_run_ = false;
  bool shutting_down_ = false;
  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> estopped_{false};
  std::thread thread_;
};

}  // namespace unfurl::daemon
