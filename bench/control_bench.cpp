// `status` latency over the control socket while a run is in progress (issue #5's target: p99 ≤
// 5 ms with 50 concurrent clients). The daemon side is the real ControlServer, ControlHandler
// and RunStateMachine; the run's steps are the test double with every step busy on the solver
// pool (2 threads spinning, as table simulations would), so the server competes for the cores.
// Each client sends `status`, waits for the reply, repeats; latencies are per request.
//
//   build/bench/control_bench [--clients 50] [--requests 200] [--no-nice]
//
// The N clients are driven two ways: a thread per client (each blocks in ControlClient::call),
// and all N connections from one thread that polls them, as load generators such as wrk do. On
// two cores the first measures the client threads' own scheduling as much as the server (52
// runnable threads share the cores); the second keeps N requests in flight on N connections
// with one client thread, so the tail is the server's.
//
// Printed: p50/p99/max for 1 client (the reference) and for N clients both ways, measured in
// the same run, and the p99 ratios.
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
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

// p with the percentiles of the latencies `all_ms` filled in (none: left at 0).
Percentiles with_latencies(Percentiles p, std::vector<double> all_ms) {
  if (all_ms.empty()) return p;
  std::sort(all_ms.begin(), all_ms.end());
  p.p50_ms = all_ms[all_ms.size() / 2];
  p.p99_ms = all_ms[std::min(all_ms.size() - 1, all_ms.size() * 99 / 100)];
  p.max_ms = all_ms.back();
  return p;
}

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
  return with_latencies(p, std::move(all));
}

// N connections driven from one thread: each sends `status`, and on its reply line sends the
// next, until it has had `requests` replies.
Percentiles measure_multiplexed(const std::string& path, int clients, int requests) {
  struct Connection {
    int fd = -1;
    std::string buffer;
    Clock::time_point sent;
    int replies = 0;
  };
  Request status;
  status.command = Command::status;
  const std::string line = encode_request(status);
  std::vector<Connection> connections(clients);
  std::vector<double> all;
  Percentiles p;
  for (auto& c : connections) {
    c.fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::snprintf(address.sun_path, sizeof address.sun_path, "%s", path.c_str());
    if (c.fd < 0 || ::connect(c.fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      p.failures += requests;
      c.replies = requests;
      continue;
    }
  }
  const auto send_status = [&](Connection& c) {
    c.sent = Clock::now();
    // A status line is far smaller than the socket buffer: it goes whole or not at all.
    if (::send(c.fd, line.data(), line.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(line.size())) {
      p.failures += requests - c.replies;
      c.replies = requests;
    }
  };
  for (auto& c : connections) {
    if (c.replies < requests) send_status(c);
  }
  std::vector<pollfd> fds;
  std::vector<Connection*> polled;
  char chunk[4096];
  for (;;) {
    fds.clear();
    polled.clear();
    for (auto& c : connections) {
      if (c.replies >= requests) continue;
      fds.push_back({c.fd, POLLIN, 0});
      polled.push_back(&c);
    }
    if (fds.empty()) break;
    if (::poll(fds.data(), fds.size(), 2000) <= 0) {
      for (Connection* c : polled) p.failures += requests - c->replies;
      break;
    }
    for (size_t k = 0; k < fds.size(); ++k) {
      if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Connection& c = *polled[k];
      const ssize_t n = ::recv(c.fd, chunk, sizeof chunk, 0);
      if (n <= 0) {
        p.failures += requests - c.replies;
        c.replies = requests;
        continue;
      }
      c.buffer.append(chunk, static_cast<size_t>(n));
      for (size_t end; (end = c.buffer.find('\n')) != std::string::npos;) {
        auto reply = parse_reply(std::string_view(c.buffer).substr(0, end));
        c.buffer.erase(0, end + 1);
        if (reply && reply->is_event) continue;
        if (!reply || !reply->ok) {
          ++p.failures;
        } else {
          all.push_back(std::chrono::duration<double, std::milli>(Clock::now() - c.sent).count());
        }
        if (++c.replies < requests) send_status(c);
      }
    }
  }
  for (auto& c : connections) {
    if (c.fd >= 0) ::close(c.fd);
  }
  return with_latencies(p, std::move(all));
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
  const Percentiles polled = measure_multiplexed(path, clients, requests);
  (void)machine.request_cancel("bench");
  machine.stop();
  server.stop();
  std::filesystem::remove_all(dir);

  std::printf("status over the control socket, run in progress, solver pool (2 threads) busy%s\n\n",
              niced ? " at nice +5 (make_solver_pool)" : " at normal priority (--no-nice)");
  std::printf(
      "| clients | driven by | requests | p50 ms | p99 ms | max ms | failures |\n"
      "|---|---|---|---|---|---|---|\n");
  const auto row = [&](int n, const char* driver, const Percentiles& q) {
    std::printf("| %d | %s | %d | %.3f | %.3f | %.3f | %zu |\n", n, driver, n * requests, q.p50_ms,
                q.p99_ms, q.max_ms, q.failures);
  };
  row(1, "1 thread", one);
  row(clients, "a thread each", many);
  row(clients, "1 polling thread", polled);
  const auto verdict = [](const Percentiles& q) {
    return q.failures == 0 && q.p99_ms <= 5.0 ? "met" : "NOT met";
  };
  std::printf(
      "\np99 with %d clients / p99 with 1: %.1fx (a thread each), %.1fx (1 polling thread)\n",
      clients, one.p99_ms > 0 ? many.p99_ms / one.p99_ms : 0.0,
      one.p99_ms > 0 ? polled.p99_ms / one.p99_ms : 0.0);
  std::printf("target p99 <= 5 ms with %d clients: %s (a thread each), %s (1 polling thread)\n",
              clients, verdict(many), verdict(polled));
  return 0;
}
