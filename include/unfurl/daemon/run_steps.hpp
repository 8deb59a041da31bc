// The work of each state of a run (run_state_machine.hpp), behind one interface so that the
// estimator (§IV) and the planner (§VI) plug in without the state machine knowing them, and tests
// use a double. The state machine owns the order, the counts, cancel/estop and the record; a
// RunSteps implementation owns the motions, the observations and the belief.
//
// Contract for implementations:
// - Every call runs on the run thread. A step may take long (motions, simulations on
//   ctx.solver_pool()); it calls ctx.check_in() at least every few seconds (the watchdog) and
//   looks at ctx.stop_requested() between motions: on cancel it finishes the motion in progress
//   and returns (ok or not), the machine then parks; on estop the drives are already stopped
//   (the machine sent the e-stop frame from the caller's thread), so it returns at once without
//   moving.
// - belief() and plan_summary() are called from the control-server thread while a step runs:
//   they must be thread-safe and quick (a snapshot under a mutex).
// - Errors are values; a step's error fails the run with that message as the reason.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/core/thread_pool.hpp"

namespace unfurl::daemon {

struct RunRequest {
  std::string garments_dir;           // the candidate catalogue
  std::vector<std::string> articles;  // candidate ids; empty = every article there
  std::string requested_by;           // PeerCredentials::describe() of who started it
};

// What one step did, for the run record and the control protocol.
struct StepReport {
  std::string summary;         // one human line: "lowest point regrasped: height 0.62 m"
  nlohmann::json observation;  // recorded as an "observation" line when not null
  nlohmann::json belief;       // a belief summary, recorded as a "belief" line when not null
  bool confident = false;      // lowest_point_regrasp / identify: the belief is decided enough
  bool goal_reached = false;   // reconfigure_step: the garment is in its desired configuration
};

// Where an attempt after a failed one starts (RunSteps::start_over).
enum class StartFrom { pick_up, lowest_point_regrasp };
inline const char* to_string(StartFrom from) {
  return from == StartFrom::pick_up ? "pick_up" : "lowest_point_regrasp";
}

class StepContext {
 public:
  virtual ~StepContext() = default;
  virtual ThreadPool& solver_pool() = 0;
  // cancel or estop was asked for; estopped() says which.
  virtual bool stop_requested() const = 0;
  virtual bool estopped() const = 0;
  // The run thread is alive (the watchdog, systemd_notify.hpp).
  virtual void check_in() = 0;
  // A free-form progress line (log, `unfurlctl log -f`).
  virtual void progress(const std::string& line) = 0;
  // Where the run's pictures go (<state_dir>/runs/<run id>/, beside its record; not created
  // yet); empty outside a run.
  virtual std::string pictures_dir() const = 0;
};

class RunSteps {
 public:
  virtual ~RunSteps() = default;
  // Loads the candidates (specs, tables) and resets the belief. Before anything moves.
  virtual Status begin(const RunRequest& request, StepContext& ctx) = 0;
  // Idle → PickUp: grasp the crumpled garment on the table and lift it.
  virtual Result<StepReport> pick_up(StepContext& ctx) = 0;
  // One lowest-point regrasp (§IV-A): the free gripper takes the lowest point, the other lets
  // go; `index` counts from 0. The machine does config.lowest_point_regrasps of them, then more
  // (up to a limit) while the report says not confident.
  virtual Result<StepReport> lowest_point_regrasp(StepContext& ctx, int index) = 0;
  // §IV-B: the hanging height update.
  virtual Result<StepReport> measure_height(StepContext& ctx) = 0;
  // §IV-C: grasp a second point, hold both at equal height, take the contour.
  virtual Result<StepReport> two_point_view(StepContext& ctx) = 0;
  // The most likely (article, grasp state); report.confident false fails the run ("not sure").
  virtual Result<StepReport> identify(StepContext& ctx) = 0;
  // §VI: the regrasp sequence to the desired pair; report.observation holds the plan. An error
  // (no reachable plan, and why) fails the run before the lay-down (the taut spread,
  // daemon/taut_spread.cpp, moves the grippers apart first).
  virtual Result<StepReport> plan(StepContext& ctx) = 0;
  // One reconfiguration step of the plan (lay down, regrasp, re-observe); `index` from 0.
  // report.goal_reached ends the run as Done.
  virtual Result<StepReport> reconfigure_step(StepContext& ctx, int index) = 0;
  // After an attempt failed, readies the next one and resets the belief; says where it starts.
  // A garment on the table is let go there and the arms park: the next attempt starts at
  // pick_up. A garment held away from the table (a gripper lost it during a lay-down, or a step
  // failed with the garment in hand) is hung from one gripper at the hang pose, the other
  // letting go: the next attempt starts at the lowest-point regrasps, as after a pick-up. An
  // error when neither is so (no gripper holds it and it is not on the table: dropped) — the
  // run then fails.
  virtual Result<StartFrom> start_over(StepContext& ctx) = 0;
  // Both arms to their park pose, grippers as they are. Called after a cancel or a failure, and
  // at daemon start after an interrupted run (ctx then belongs to no run).
  virtual Status park(StepContext& ctx) = 0;

  // Snapshots for the control protocol; null when there is nothing to show.
  virtual nlohmann::json belief(int top) const = 0;
  virtual nlohmann::json plan_summary() const = 0;
};

}  // namespace unfurl::daemon
