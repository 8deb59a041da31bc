// The paper's end-to-end experiment (§VII-C, Table II) in the world: for each run a fresh served
// world (`unfurl-world serve`, its own process, a crumpled garment from a garment file and a
// seed) and a fresh `unfurld` on its loopback bus, driven over the control socket as an operator
// would (`start`, then `status` until the run ends); the run record says how far it got and why
// it stopped, the world's ground truth what was really held. Nothing of the world reaches the
// daemon but frames and drive reports.
//
// Failure causes (the paper's, plus what this build adds): unreachable (a grasp point the arms
// cannot reach), wrong grasp state (the identified article or grasp state is not the truth),
// multi-point grasp (a gripper holds cloth more than 5 cm apart in the rest shape), solver (a
// simulation did not solve), not built (a step this build does not have yet), other.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/garment/garment_mesh.hpp"

namespace unfurl::eval {

struct EndToEndSetup {
  std::string bin_dir;                // where unfurl-world and unfurld are
  std::string firmware_dir;           // pr2.yaml, camera.yaml, planner.yaml, estimator.yaml
  std::string candidates_dir;         // the catalogue `start --garments` names
  std::vector<std::string> articles;  // candidate ids; empty = every article there
  std::string tables_dir;             // hanging and pair tables, shared by the runs
  std::string work_dir;               // one directory per run: sockets, state, logs, truth
  int run_timeout_s = 1800;
};

// One reconfigure step against the world's truth after it (truth-after-step-<attempt>-<N>.json,
// or the end's truth for the run's last step): the pair the step meant to take, and the state
// the held-state match put first (equal to it when none fitted better), each up to symmetries.
struct StepAgainstTruth {
  int attempt = 1, step = 0;
  std::array<int, 2> meant{-1, -1}, best{-1, -1};
  double meant_error_m = std::numeric_limits<double>::infinity();
  double best_error_m = std::numeric_limits<double>::infinity();
};

struct EndToEndRun {
  std::string garment_id;
  std::uint64_t seed = 0;
  std::string dir;          // the run's directory under work_dir
  std::string record_path;  // the daemon's run record (JSON lines); empty when no run started
  std::string result;       // the run record's: done, failed, cancelled; "no run" when none started
  std::string reached;      // the last state the run entered
  std::string reason;       // why it ended, when it failed
  std::string cause;        // classify_end_to_end; empty when done and right
  double duration_s = 0;
  std::string identified_article;  // empty when the run did not identify
  bool article_correct = false;
  // The MAP grasp state at Identify against what the world's grippers held then (the truth file
  // as it was when the run entered Plan), up to symmetries; of the last attempt.
  double grasp_error_m = std::numeric_limits<double>::infinity();
  bool grasp_correct = false;
  std::array<int, 2> map_vertices{-1, -1};  // the MAP grasp state's (left, right) vertices
  // Per gripper (left, right), the rest-shape points the world's grippers held (metres): as the
  // run entered Plan, and at the end.
  std::array<std::vector<Eigen::Vector2d>, 2> held_at_identify_uv_m, held_at_end_uv_m;
  int plan_steps = -1;  // -1 without a plan
  int attempts = 0;     // the run's attempts (a failed one can start over: RunPolicy::max_attempts)
  // At the end: what the grippers hold against the article's desired pair (either order), from
  // the truth; the paper's success test.
  double goal_error_m = std::numeric_limits<double>::infinity();
  bool goal_correct = false;
  bool multi_point_grasp = false;       // at the end, from the truth
  std::vector<StepAgainstTruth> steps;  // the identified article's; empty when it was wrong
  bool success() const { return result == "done" && goal_correct; }
};

// One run; an Error only when the run could not be set up (a binary or file missing, a process
// that did not start); a run that fails is a result.
Result<EndToEndRun> run_end_to_end(const EndToEndSetup& setup, const std::string& garment_file,
                                   std::uint64_t seed,
                                   const std::function<void(const std::string&)>& progress = {});

// The reconfigure steps of a run record (`record_path`), each scored against the world's truth
// after it in `run_dir` (truth-after-step-<attempt>-<N>.json; the run's last step, when it has
// none, against `held_at_end`) on the identified article's `mesh`. A step without a truth keeps
// infinite errors.
std::vector<StepAgainstTruth> steps_against_truth(
    const std::string& record_path, const std::string& run_dir, const garment::GarmentMesh& mesh,
    const std::array<std::vector<Eigen::Vector2d>, 2>& held_at_end);

// Per gripper (left, right), the rest-shape points (world::HeldPoint's uv_m) the world's grippers
// held, from a truth file it wrote (truth.json, truth-at-identify.json). An Error naming the file
// and what is wrong when it does not read, is not JSON or has no "held" with a left and a right
// list of points.
Result<std::array<std::vector<Eigen::Vector2d>, 2>> read_held_points(const std::string& truth_path);

// The cause of a run that did not succeed, from where it stopped, its reason and the truth.
std::string classify_end_to_end(const EndToEndRun& run);

// report.md (Table II: runs, successes, failures by cause; one row per run) in `dir`, atomically.
Status write_end_to_end_report(const std::string& dir, std::span<const EndToEndRun> runs,
                               const std::string& command);

}  // namespace unfurl::eval
