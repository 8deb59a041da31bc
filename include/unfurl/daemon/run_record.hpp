// Run records: one JSON-lines file per run under <state_dir>/runs/ (run-000001.jsonl, ...), each
// line appended and fdatasync'ed before the call returns, so a crash loses at most the line being
// written (the reader reports a torn last line as a bad line). A record is appended, never
// rewritten, which is why it does not go through write_file_atomic.
//
// Every line: {"type":T,"run":ID,"time":"2026-12-13T14:01:02.345Z","t_s":SECONDS_SINCE_START,
// "data":{...}} with T one of start, state, observation, belief, plan, end. The end record's data
// is {"result":"done"|"failed"|"cancelled"|"estopped"|"interrupted","reason":...}.
//
// At daemon start, mark_interrupted() gives every run without an end record one
// ("interrupted"): such a run was cut short by a crash or power loss, and the daemon must park
// the arms before anything else moves (unfurld does so right after).
#pragma once

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/hw/unix_socket.hpp"

namespace unfurl::daemon {

// An open run's file.
class RunRecord {
 public:
  RunRecord(RunRecord&&) = default;
  RunRecord& operator=(RunRecord&&) = default;

  const std::string& id() const { return id_; }
  const std::string& path() const { return path_; }
  double elapsed_s() const;
  // Appends one line and syncs it.
  Status append(std::string_view type, const nlohmann::json& data);
  Status end(std::string_view result, std::string_view reason);

 private:
  friend class RunStore;
  RunRecord(hw::UniqueFd fd, std::string id, std::string path);
  hw::UniqueFd fd_;
  std::string id_;
  std::string path_;
  std::chrono::steady_clock::time_point started_;
};

struct RunSummary {
  std::string id;
  std::string started;  // ISO 8601 UTC, from the start record
  std::string result;   // from the end record; "unfinished" without one
  std::string reason;
  double duration_s = 0;            // t_s of the last record
  std::vector<std::string> states;  // in order
  size_t records = 0;
  nlohmann::json to_json() const;
};

struct RunList {
  std::vector<RunSummary> runs;       // oldest first
  std::vector<std::string> problems;  // "run-000002.jsonl:7: not JSON: ..."
};

class RunStore {
 public:
  explicit RunStore(std::string state_dir);
  const std::string& runs_dir() const { return runs_dir_; }

  // Creates <state_dir>/runs if missing.
  Status prepare();
  // Appends an "interrupted" end record to every run that has none; returns their ids.
  Result<std::vector<std::string>> mark_interrupted();
  // A new run file (the next id) with its start record.
  Result<RunRecord> begin(const nlohmann::json& start_data);
  // The last `count` runs; unreadable files and bad lines are reported in `problems`.
  RunList last(size_t count) const;

 private:
  Result<std::vector<std::string>> run_files() const;  // sorted file names
  std::string state_dir_;
  std::string runs_dir_;
};

// Reads one run file; bad lines go to `problems` (with file:line), never stop the read.
RunSummary read_run(const std::string& path, std::vector<std::string>& problems);

// "2026-12-13T14:01:02.345Z".
std::string utc_timestamp_now();

}  // namespace unfurl::daemon
