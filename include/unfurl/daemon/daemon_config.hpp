// unfurld's configuration (firmware-config/unfurld.yaml; the file documents every field). Relative
// paths in it are relative to the file's directory, so the same file works from the repository
// and from the installed tree. A bad file is refused naming file:line, field and value.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/daemon/run_state_machine.hpp"

namespace unfurl::daemon {

enum class CanTransportKind { loopback, socketcan };

struct DaemonConfig {
  std::string source;  // the file, for messages
  // control:
  std::string socket_path = "/run/unfurld/control.sock";
  std::string socket_group;               // "" = the daemon's own group
  std::vector<std::string> admin_groups;  // may send control commands besides owner and root
  bool root_allowed = true;
  // state_dir: run records live in <state_dir>/runs
  std::string state_dir = "/var/lib/unfurld";
  // can:
  CanTransportKind can_transport = CanTransportKind::loopback;
  std::string can_loopback_socket;  // transport: loopback
  std::string can_interface;        // transport: socketcan
  int can_state_deadline_ms = 500;
  // camera:
  std::string camera_socket;
  int camera_stale_after_ms = 2000;
  // the rest
  int solver_threads = 2;
  std::string robot_model;   // pr2.yaml
  std::string garments_dir;  // the catalogue `start` and `garments.*` use by default
  std::string tables_dir;    // where unfurl-tables writes <id>.hanging.tbl, <id>.pairs.K-of-N.tbl
  std::array<std::array<double, 7>, 2> park_rad{};  // [left, right] arm joints at park
  int bring_up_timeout_ms = 20'000;  // CAN reports and a first camera frame within this
  int park_timeout_ms = 20'000;
  int solver_silence_ms = 60'000;  // a pool that runs no probe task this long trips the watchdog
  int run_silence_ms = 30'000;     // a run thread that does not check in this long trips it
  RunPolicy run;
};

Result<DaemonConfig> load_daemon_config(const std::string& path);
// `base_dir` resolves relative paths.
Result<DaemonConfig> parse_daemon_config(const std::string& yaml_text, const std::string& source,
                                         const std::string& base_dir);

}  // namespace unfurl::daemon
