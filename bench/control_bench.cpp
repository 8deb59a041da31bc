// `status` latency over the control socket while a run is in progress (issue #5's target: p99 ≤
// 5 ms with 50 concurrent clients). The daemon side is the real ControlServer, ControlHandler
// and RunStateMachine; the run's steps are the test double with every step busy on the solver
// pool (2 threads spinning, as table simulations would), so the server competes for the cores.
// Each client sends `status`, waits for the reply, repeats; latencies are per request.
//
//   build/bench/control_bench [--clients 50] [--requests 200] [--no-nice]
//
// Printed: p50/p99/max for 1 client (the reference) and for N clients, measured in the same
// run, and their p99 ratio.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "../tests/daemon/fake_run_steps.hpp"
#include "unfurl/daemon/control_client.hpp"
#include "unfurl/daemon/control_handler.hpp"
#include "unfurl/daemon/control_server.hpp"
#include "unfurl/daemon/control_socket.hpp"
#include "unfurl/daemon/solver_pool.hpp"

namespace {

using namespace unfurl;
using namespace unfurl::daemon;
using Clock = std::chrono::steady_clock;

// Steps that keep the solver pool busy for their whole duration.
class BusySteps : public testing::FakeRunSteps {
 public:
  explicit BusySteps(ThreadPool& pool) : pool_(pool) {}
  Result<StepReport> pick_up(StepContext& ctx) override {
    std::atomic<bool> done{false};
    std::thread load([&] {
      while (!done && !ctx.stop_requested()) {
        pool_.parallel_for(64, [](size_t, size_t) {
          const auto until = Clock::now() + std::chrono::milliseconds(5);
          volatile double x = 1;
          while (Clock::now() < until) x = x * 1.0000001 + 1e-9;
        });
      }
    });
    while (!ctx.stop_requested()) {
      ctx.check_in();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    done = true;
    load.join();
    return StepReport{"picked up", nullptr, nullptr, false, false};
  }

 private:
  ThreadPool& pool_;
};

struct Percentiles {
  double p50_ms = 0, p99_ms = 0, max_ms = 0;
  size_t failures = 0;
};

Percentiles measure(const std::string& path, int clients, int requests) {
  std::vector<std::vector<double>> per_client(clients);
  std::atomic<size_t> failures{0};
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&, c] {
      auto client = ControlClient::connect(path);
      if (!client) {
        failures += requests;
        return;
      }
      Request status;
      status.command = Command::status;
      for (int k = 0; k < requests; ++k) {
        const auto t0 = Clock::now();
        auto reply = client->call(status, 2000);
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        if (!reply || !reply->ok) {
          ++failures;
          continue;
        }
        per_client[c].push_back(ms);
      }
    });
  }
  for (auto& t : threads) t.join();
  std::vector<double> all;
  for (auto& v : per_client) all.insert(all.end(), v.begin(), v.end());
  Percentiles p;
  p.failures = failures;
  if (all.empty()) return p;
  std::sort(all.begin(), all.end());
  p.p50_ms = all[all.size() / 2];
  p.p99_ms = all[std::min(all.size() - 1, all.size() * 99 / 100)];
  p.max_ms = all.back();
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  int clients = 50, requests = 200;
  for (int k = 1; k + 1 < argc; k += 2) {
    if (std::strcmp(argv[k], "--clients") == 0) clients = std::atoi(argv[k + 1]);
    if (std::strcmp(argv[k], "--requests") == 0) requests = std::atoi(argv[k + 1]);
  }
  char pattern[] = "/tmp/unfurl-control-bench-XXXXXX";
  if (!mkdtemp(pattern)) return 1;
  const std::string dir = pattern;
  const std::string path = dir + "/control.sock";

  const bool niced = !(argc > 1 && std::strcmp(argv[argc - 1], "--no-nice") == 0);
  std::unique_ptr<ThreadPool> pool_owner =
      niced ? make_solver_pool(2) : std::make_unique<ThreadPool>(2);
  ThreadPool& pool = *pool_owner;
  BusySteps steps(pool);
  RunStore store(dir + "/state");
  if (!store.prepare()) return 1;
  RunStateMachine machine(steps, pool, store, RunPolicy{}, nullptr);
  DaemonConfig config;
  config.garments_dir = "garments/test";
  config.state_dir = dir + "/state";
  EventLog events;
  ControlHandler handler(config, machine, steps, store, events);
  auto socket = acquire_control_socket({path, "", 0660, 128});
  if (!socket) {
    std::fprintf(stderr, "%s\n", socket.error().message.c_str());
    return 1;
  }
  ControlServer server(std::move(socket->fd), handler, AccessPolicy{::getuid(), {}, true});
  if (!machine.start() || !server.start()) return 1;
  if (!machine.request_start({"garments/test", {}, "bench"})) return 1;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the run is in PickUp, pool busy

  const Percentiles one = measure(path, 1, requests);
  const Percentiles many = measure(path, clients, requests);
  (void)machine.request_cancel("bench");
  machine.stop();
  server.stop();
  std::filesystem::remove_all(dir);

  std::printf("status over the control socket, run in progress, solver pool (2 threads) busy%s\n\n",
              niced ? " at nice +5 (make_solver_pool)" : " at normal priority (--no-nice)");
  std::printf(
      "| clients | requests | p50 ms | p99 ms | max ms | failures |\n|---|---|---|---|---|---|\n");
  std::printf("| 1 | %d | %.3f | %.3f | %.3f | %zu |\n", requests, one.p50_ms, one.p99_ms,
              one.max_ms, one.failures);
  std::printf("| %d | %d | %.3f | %.3f | %.3f | %zu |\n", clients, clients * requests, many.p50_ms,
              many.p99_ms, many.max_ms, many.failures);
  std::printf("\np99 with %d clients / p99 with 1: %.1fx; target p99 <= 5 ms: %s\n", clients,
              one.p99_ms > 0 ? many.p99_ms / one.p99_ms : 0.0,
              many.p99_ms <= 5.0 ? "met" : "NOT met");
  return 0;
}
