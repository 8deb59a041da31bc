// unfurld: the daemon (issue #5). Drives the robot (or the world, over the loopback transports),
// runs the state machine, answers the control socket, and talks to systemd.
//
//   unfurld [--config firmware-config/unfurld.yaml]
//
// Start-up order: config → robot model → run store (runs left without an end record are marked
// interrupted) → control socket (passed by systemd, or created) → CAN transport and camera up →
// park the arms if a run was interrupted, before anything else moves → threads (solver pool,
// run thread, control server, watchdog supervisor) → READY=1. SIGTERM/SIGINT: STOPPING=1, a run
// in progress is cancelled (the arms park), threads stop, exit 0.
//
// Exit status: 0 after a clean stop, 1 on bad configuration or hardware that does not come up
// (message on stderr), 2 on usage.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>

#include "unfurl/core/allocator.hpp"
#include "unfurl/core/log.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/core/thread_pool.hpp"
#include "unfurl/daemon/control_handler.hpp"
#include "unfurl/daemon/control_server.hpp"
#include "unfurl/daemon/control_socket.hpp"
#include "unfurl/daemon/daemon_config.hpp"
#include "unfurl/daemon/event_log.hpp"
#include "unfurl/daemon/garment_run_steps.hpp"
#include "unfurl/daemon/hardware_rig.hpp"
#include "unfurl/daemon/run_record.hpp"
#include "unfurl/daemon/run_state_machine.hpp"
#include "unfurl/daemon/solver_pool.hpp"
#include "unfurl/daemon/systemd_notify.hpp"
#include "unfurl/estimate/estimator_config.hpp"
#include "unfurl/plan/planner_config.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"

namespace {

using namespace unfurl;
using namespace unfurl::daemon;

int fail(const std::string& message) {
  log::error(cat("unfurld: ", message));
  return 1;
}

Result<AccessPolicy> access_policy(const DaemonConfig& config) {
  AccessPolicy policy;
  policy.owner_uid = ::getuid();
  policy.root_allowed = config.root_allowed;
  for (const std::string& name : config.admin_groups) {
    auto gid = group_id(name);
    if (!gid) return Error{cat(config.source, ": control.admin_groups: ", gid.error().message)};
    policy.admin_gids.push_back(*gid);
  }
  return policy;
}

int run(const std::string& config_path) {
  auto config = load_daemon_config(config_path);
  if (!config) return fail(config.error().message);
  auto robot = robot::load_robot_model(config->robot_model);
  if (!robot) return fail(robot.error().message);
  auto calibration = vision::load_camera_calibration(config->camera_calibration);
  if (!calibration) return fail(calibration.error().message);
  // The fitted parameters when estimator.yaml exists (unfurl-fit), the defaults otherwise.
  estimate::EstimatorParameters parameters;
  if (std::filesystem::exists(config->estimator_config)) {
    auto fitted = estimate::load_estimator_config(config->estimator_config);
    if (!fitted) return fail(fitted.error().message);
    parameters = fitted->parameters;
    log::info(cat("estimator parameters from ", config->estimator_config));
  } else {
    log::info(cat("estimator parameters: defaults (no ", config->estimator_config, ")"));
  }
  auto planner = plan::load_planner_config(config->planner_config);
  if (!planner) return fail(planner.error().message);
  auto policy = access_policy(*config);
  if (!policy) return fail(policy.error().message);

  RunStore store(config->state_dir);
  if (auto s = store.prepare(); !s) return fail(cat("state directory: ", s.error().message));
  auto interrupted = store.mark_interrupted();
  if (!interrupted) return fail(cat("run records: ", interrupted.error().message));
  for (const auto& id : *interrupted) {
    log::warning(cat(id, " has no end record: marked interrupted; the arms park first"));
  }

  auto socket = acquire_control_socket({config->socket_path, config->socket_group, 0660, 64});
  if (!socket) return fail(socket.error().message);
  log::info(socket->activated ? "control socket: passed by systemd"
                              : cat("control socket: ", config->socket_path));

  SystemdNotifier notifier;
  notifier.status("bringing up the CAN bus and the camera");
  auto rig = HardwareRig::connect(*config, *robot);
  if (!rig) return fail(rig.error().message);
  if (auto s = (*rig)->bring_up(config->bring_up_timeout_ms); !s) return fail(s.error().message);
  log::info(cat("hardware up: ", (*rig)->bus().transport_name()));
  if (!interrupted->empty()) {
    notifier.status("parking the arms after an interrupted run");
    if (auto s = (*rig)->park(config->park_rad, config->park_timeout_ms, nullptr); !s) {
      return fail(cat("after an interrupted run: ", s.error().message));
    }
    log::notice("arms parked after the interrupted run");
  }

  std::unique_ptr<ThreadPool> pool_owner =
      make_solver_pool(static_cast<size_t>(config->solver_threads));
  ThreadPool& pool = *pool_owner;
  GarmentRunSteps steps(**rig, *robot, *config, *calibration, parameters, *planner);
  RunStateMachine machine(steps, pool, store, config->run, [&] { return (*rig)->bus().estop(); });
  machine.set_estop_reset([&] { return (*rig)->bus().reset_estop(); });
  EventLog events;

  ThreadSupervisor supervisor([&] { notifier.watchdog(); });
  Heartbeat& server_beat = supervisor.enroll("control server", 5000);
  Heartbeat& run_beat = supervisor.enroll("run thread", config->run_silence_ms);
  Heartbeat& pool_beat = supervisor.enroll("solver pool", config->solver_silence_ms);
  HardwareRig& hardware = **rig;
  supervisor.watch_counter("CAN bus thread", 2000,
                           [&] { return hardware.bus().heartbeats_sent(); });
  supervisor.watch_counter("camera thread", config->camera_stale_after_ms,
                           [&] { return hardware.camera().frames_received(); });
  PoolProbe probe(pool, pool_beat);
  supervisor.set_before_tick([&] { probe.post(); });

  ControlServer* control_server = nullptr;  // set below; the handler runs on its thread
  ControlHandler handler(*config, machine, steps, store, events, [&] {
    nlohmann::json health = hardware.health();
    if (control_server) {
      const ControlServerStats stats = control_server->stats();
      health["control"] = {{"clients", stats.clients},
                           {"requests", stats.requests},
                           {"error_replies", stats.error_replies},
                           {"dropped_slow", stats.dropped_slow},
                           {"refused_full", stats.refused_full}};
    }
    const Status alive = supervisor.all_alive();
    health["watchdog"] = {{"enabled", notifier.watchdog_usec() > 0},
                          {"threads", alive ? std::string("ok") : alive.error().message}};
    return health;
  });
  ControlServer server(std::move(socket->fd), handler, *policy);
  control_server = &server;
  server.set_heartbeat([&] { server_beat.check_in(); });
  events.set_sink([&](const nlohmann::json& event) { server.publish("log", event); });
  machine.set_heartbeat([&] { run_beat.check_in(); });
  machine.set_progress_sink([&](const std::string& line) {
    server.publish("log", {{"message", line}});
  });
  machine.set_observer([&](const RunStatus& status) {
    notifier.status(status.line());
    server.publish("state", status.to_json());
  });

  if (auto s = machine.start(); !s) return fail(s.error().message);
  if (auto s = server.start(); !s) {
    machine.stop();
    return fail(s.error().message);
  }
  // Without systemd's watchdog the supervisor still runs (and logs a silent thread) every 2 s.
  const int interval_ms = notifier.watchdog_interval_ms();
  supervisor.start(interval_ms > 0 ? interval_ms : 2000);
  notifier.ready();
  notifier.status(machine.status().line());
  events.write(log::Level::notice, cat("unfurld ready (pid ", ::getpid(), ")"));

  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);

  notifier.stopping();
  events.write(log::Level::notice, cat("unfurld stopping (", strsignal(signal_number), ")"));
  supervisor.stop();
  machine.stop();  // a run in progress is cancelled and parks
  server.stop();
  (*rig)->shut_down();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  unfurl::keep_freed_heap_memory();  // many predicted contours: core/allocator.hpp
  // Blocked in every thread (they inherit the mask), received by sigwait() in main only.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  CLI::App app{"unfurld: the unfurl daemon"};
  std::string config_path = "firmware-config/unfurld.yaml";
  app.add_option("--config", config_path, "configuration file (YAML)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return run(config_path);
}
