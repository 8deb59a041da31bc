// The real unfurld binary as systemd runs it: socket-activated (LISTEN_FDS/LISTEN_PID, the
// listening socket at fd 3), NOTIFY_SOCKET and WATCHDOG_USEC set, against `unfurl-world serve
// --fast` over the loopback transports. Checks READY=1 (only after CAN, camera and socket are
// up), STATUS= lines, WATCHDOG=1 keep-alives, STOPPING=1 and a clean exit; that `unfurlctl`
// answers with its exit codes; and that a run left without an end record is marked interrupted.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/daemon/run_record.hpp"

extern char** environ;

namespace unfurl::daemon {
namespace {

std::string env_or(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value ? value : fallback;
}

std::string read_line(int fd, int timeout_ms) {
  std::string line;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;
    char c = 0;
    if (read(fd, &c, 1) != 1) break;
    if (c == '\n') return line;
    line += c;
  }
  return line;
}

int bound_socket(const std::string& path, int type) {
  int fd = ::socket(AF_UNIX, type | SOCK_CLOEXEC, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) return -1;
  return fd;
}

struct ToolResult {
  int exit_code = -1;
  std::string out;
};

// Runs a tool to completion, capturing stdout.
ToolResult run_tool(std::vector<std::string> args) {
  int out[2];
  if (pipe(out) != 0) return {};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, out[0]);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out[1]);
  ToolResult result;
  if (spawned != 0) {
    close(out[0]);
    return result;
  }
  char buffer[4096];
  ssize_t n = 0;
  while ((n = read(out[0], buffer, sizeof buffer)) > 0) result.out.append(buffer, n);
  close(out[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

class UnfurldSystemTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/unfurld-sys-XXXXXX";
    ASSERT_TRUE(mkdtemp(pattern));
    dir_ = pattern;
    source_ = env_or("UNFURL_SOURCE_DIR", ".");
    bin_ = env_or("UNFURL_BIN", "build/bin");
    spawn_world();
  }
  void TearDown() override {
    for (pid_t* pid : {&daemon_, &world_}) {
      if (*pid > 0) {
        kill(*pid, SIGKILL);
        int status = 0;
        waitpid(*pid, &status, 0);
      }
    }
    if (notify_fd_ >= 0) close(notify_fd_);
    if (HasFailure()) {
      std::ifstream log(dir_ + "/unfurld.log");
      std::cerr << "unfurld's log:\n" << log.rdbuf() << "\n";
    }
    std::filesystem::remove_all(dir_);
  }

  void spawn_world() {
    const std::string binary = bin_ + "/unfurl-world";
    int out[2];
    ASSERT_EQ(pipe(out), 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    std::vector<std::string> args = {binary,          "serve",
                                     "--garment",     source_ + "/garments/test/hand_towel.yaml",
                                     "--seed",        "4",
                                     "--bus",         dir_ + "/can.sock",
                                     "--camera",      dir_ + "/camera.sock",
                                     "--robot",       source_ + "/firmware-config/pr2.yaml",
                                     "--calibration", source_ + "/firmware-config/camera.yaml",
                                     "--fast"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ASSERT_EQ(posix_spawn(&world_, binary.c_str(), &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    close(out[1]);
    const std::string ready = read_line(out[0], 90'000);
    close(out[0]);
    ASSERT_NE(ready.find("\"ready\":true"), std::string::npos) << "world not ready: " << ready;
  }

  void write_config() {
    const std::string config =
        "control:\n  socket: " + dir_ + "/unused.sock\n" + "state_dir: " + dir_ + "/state\n" +
        "can:\n  transport: loopback\n  loopback_socket: " + dir_ + "/can.sock\n" +
        "camera:\n  socket: " + dir_ + "/camera.sock\n" + "solver_threads: 2\n" +
        "robot_model: " + source_ + "/firmware-config/pr2.yaml\n" + "garments_dir: " + source_ +
        "/garments/test\n" + "tables_dir: " + dir_ + "/tables\n" +
        "park:\n  left_rad: [0.6, 1.0, 1.5, -1.8, 0.0, -0.8, 0.0]\n"
        "  right_rad: [-0.6, 1.0, -1.5, -1.8, 0.0, -0.8, 0.0]\n"
        "timeouts_ms:\n  bring_up: 60000\n  park: 60000\n";
    ASSERT_TRUE(write_file_atomic(dir_ + "/unfurld.yaml", config));
  }

  // fork + exec so that LISTEN_PID can be the child's own pid, written after the fork without
  // anything but async-signal-safe calls.
  void spawn_daemon(int listen_fd) {
    const std::string binary = bin_ + "/unfurld";
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e) {
      if (std::strncmp(*e, "LISTEN_", 7) != 0 && std::strncmp(*e, "NOTIFY_SOCKET=", 14) != 0 &&
          std::strncmp(*e, "WATCHDOG_", 9) != 0) {
        env.emplace_back(*e);
      }
    }
    env.push_back("LISTEN_FDS=1");
    env.push_back("NOTIFY_SOCKET=" + dir_ + "/notify");
    env.push_back("WATCHDOG_USEC=1000000");
    env.push_back("LISTEN_PID=          ");  // digits go here in the child
    std::vector<char*> envp;
    for (auto& e : env) envp.push_back(e.data());
    envp.push_back(nullptr);
    char* pid_slot = env.back().data() + std::strlen("LISTEN_PID=");
    std::vector<std::string> args = {binary, "--config", dir_ + "/unfurld.yaml"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int log_fd = ::open((dir_ + "/unfurld.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(log_fd, 0);
    daemon_ = fork();
    ASSERT_GE(daemon_, 0);
    if (daemon_ == 0) {
      long pid = getpid();
      char digits[16];
      int n = 0;
      while (pid > 0) {
        digits[n++] = static_cast<char>('0' + pid % 10);
        pid /= 10;
      }
      for (int k = 0; k < n; ++k) pid_slot[k] = digits[n - 1 - k];
      pid_slot[n] = '\0';
      dup2(listen_fd, 3);  // SD_LISTEN_FDS_START; dup2 clears close-on-exec
      dup2(log_fd, STDERR_FILENO);
      execve(binary.c_str(), argv.data(), envp.data());
      _exit(127);
    }
    close(log_fd);
  }

  // Datagrams from the daemon until `want` arrives or timeout_ms passes.
  bool wait_for_notification(const std::string& want, int timeout_ms) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{notify_fd_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) {
        int status = 0;
        if (daemon_ > 0 && waitpid(daemon_, &status, WNOHANG) == daemon_) {
          daemon_ = -1;
          return false;  // it died
        }
        continue;
      }
      char buffer[1024];
      const ssize_t n = recv(notify_fd_, buffer, sizeof buffer, 0);
      if (n <= 0) continue;
      const std::string message(buffer, static_cast<size_t>(n));
      notifications_.push_back(message);
      if (message.find(want) != std::string::npos) return true;
    }
    return false;
  }

  std::vector<std::string> notifications_;
  std::string dir_, source_, bin_;
  pid_t world_ = -1, daemon_ = -1;
  int notify_fd_ = -1;
};

TEST_F(UnfurldSystemTest, SocketActivatedDaemonNotifiesSystemdAndAnswersUnfurlctl) {
  write_config();
  // A run a crash left without an end record.
  std::filesystem::create_directories(dir_ + "/state/runs");
  ASSERT_TRUE(write_file_atomic(dir_ + "/state/runs/run-000001.jsonl",
                                "{\"type\":\"start\",\"run\":\"run-000001\",\"time\":\"x\","
                                "\"t_s\":0,\"data\":{}}\n"));
  notify_fd_ = bound_socket(dir_ + "/notify", SOCK_DGRAM);
  ASSERT_GE(notify_fd_, 0);
  const std::string control = dir_ + "/control.sock";
  const int listen_fd = bound_socket(control, SOCK_STREAM);
  ASSERT_GE(listen_fd, 0);
  ASSERT_EQ(listen(listen_fd, 16), 0);
  spawn_daemon(listen_fd);
  close(listen_fd);

  ASSERT_TRUE(wait_for_notification("READY=1", 90'000)) << "no READY=1";
  bool saw_status = false;
  for (const auto& n : notifications_) saw_status = saw_status || n.rfind("STATUS=", 0) == 0;
  EXPECT_TRUE(saw_status) << "no STATUS= line before READY";
  ASSERT_TRUE(wait_for_notification("WATCHDOG=1", 3000)) << "no WATCHDOG=1 within 3 s";

  // The interrupted run is marked, and was dealt with before READY.
  RunStore store(dir_ + "/state");
  const RunList runs = store.last(5);
  ASSERT_EQ(runs.runs.size(), 1u);
  EXPECT_EQ(runs.runs[0].result, "interrupted");

  const std::string ctl = bin_ + "/unfurlctl";
  ToolResult status = run_tool({ctl, "--socket", control, "--json", "status"});
  ASSERT_EQ(status.exit_code, 0) << status.out;
  auto json = nlohmann::json::parse(status.out, nullptr, false);
  ASSERT_FALSE(json.is_discarded()) << status.out;
  EXPECT_EQ(json["state"], "Idle");
  EXPECT_EQ(json["health"]["can"]["health"], "ok");
  EXPECT_EQ(json["health"]["camera"]["health"], "ok");
  EXPECT_EQ(json["health"]["watchdog"]["threads"], "ok");

  // Exit codes: a refused start is 1, bad usage 2, no daemon 3.
  EXPECT_EQ(run_tool({ctl, "--socket", control, "start", "--article", "no_such"}).exit_code, 1);
  EXPECT_EQ(run_tool({ctl, "--socket", control, "frobnicate"}).exit_code, 2);
  EXPECT_EQ(run_tool({ctl, "--socket", dir_ + "/nobody.sock", "status"}).exit_code, 3);

  // A run with the placeholder steps fails before anything moves, parks, and is recorded.
  ASSERT_EQ(run_tool({ctl, "--socket", control, "start", "--article", "hand_towel"}).exit_code, 0);
  ASSERT_TRUE(wait_for_notification("Failed", 30'000)) << "the run never failed";
  ASSERT_TRUE(wait_for_notification("STATUS=idle", 60'000)) << "the run never ended";
  ToolResult listed = run_tool({ctl, "--socket", control, "--json", "runs", "--last", "1"});
  ASSERT_EQ(listed.exit_code, 0);
  auto last = nlohmann::json::parse(listed.out, nullptr, false);
  ASSERT_FALSE(last.is_discarded()) << listed.out;
  ASSERT_EQ(last["runs"].size(), 1u);
  EXPECT_EQ(last["runs"][0]["id"], "run-000002");
  EXPECT_EQ(last["runs"][0]["result"], "failed");
  EXPECT_NE(last["runs"][0]["reason"].get<std::string>().find("not plugged in"), std::string::npos)
      << last.dump();

  ASSERT_EQ(kill(daemon_, SIGTERM), 0);
  EXPECT_TRUE(wait_for_notification("STOPPING=1", 10'000));
  int exit_status = 0;
  ASSERT_EQ(waitpid(daemon_, &exit_status, 0), daemon_);
  daemon_ = -1;
  EXPECT_TRUE(WIFEXITED(exit_status) && WEXITSTATUS(exit_status) == 0) << exit_status;
}

}  // namespace
}  // namespace unfurl::daemon
