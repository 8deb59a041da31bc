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
#include <tuple>
#include <vector>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/daemon/daemon_config.hpp"
#include "unfurl/daemon/run_record.hpp"
#include "unfurl/robot/robot_model.hpp"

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

// unfurld as systemd starts it: `listen_fd` at fd 3 with LISTEN_FDS=1 and LISTEN_PID = its own
// pid, NOTIFY_SOCKET and WATCHDOG_USEC=1 s set, stderr to `log_path`. fork + exec, because
// LISTEN_PID must be the child's pid: it is written after the fork with nothing but
// async-signal-safe operations.
pid_t spawn_unfurld(const std::string& binary, const std::string& config, int listen_fd,
                    const std::string& notify_path, const std::string& log_path) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    if (std::strncmp(*e, "LISTEN_", 7) != 0 && std::strncmp(*e, "NOTIFY_SOCKET=", 14) != 0 &&
        std::strncmp(*e, "WATCHDOG_", 9) != 0) {
      env.emplace_back(*e);
    }
  }
  env.push_back("LISTEN_FDS=1");
  env.push_back("NOTIFY_SOCKET=" + notify_path);
  env.push_back("WATCHDOG_USEC=1000000");
  env.push_back("LISTEN_PID=          ");  // digits go here in the child
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  char* pid_slot = env.back().data() + std::strlen("LISTEN_PID=");
  std::vector<std::string> args = {binary, "--config", config};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    long own = getpid();
    char digits[16];
    int n = 0;
    while (own > 0) {
      digits[n++] = static_cast<char>('0' + own % 10);
      own /= 10;
    }
    for (int k = 0; k < n; ++k) pid_slot[k] = digits[n - 1 - k];
    pid_slot[n] = '\0';
    dup2(log_fd, STDERR_FILENO);  // first: log_fd may be 3 itself
    if (listen_fd == 3) {
      fcntl(3, F_SETFD, 0);
    } else {
      dup2(listen_fd, 3);  // SD_LISTEN_FDS_START; dup2 clears close-on-exec
    }
    execve(binary.c_str(), argv.data(), envp.data());
    _exit(127);
  }
  close(log_fd);
  return pid;
}

// Waits for the process; its exit code, -1 when it did not exit normally.
int exit_code_of(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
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
                                     "--truth",       dir_ + "/truth.json",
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
        "robot_model: " + source_ + "/firmware-config/pr2.yaml\n" +
        "camera_calibration: " + source_ + "/firmware-config/camera.yaml\n" +
        "planner_config: " + source_ + "/firmware-config/planner.yaml\n" +
        "garments_dir: " + source_ + "/garments/test\n" + "tables_dir: " + dir_ + "/tables\n" +
        "park:\n  left_rad: [0.6, 1.0, 1.5, -1.8, 0.0, -0.8, 0.0]\n"
        "  right_rad: [-0.6, 1.0, -1.5, -1.8, 0.0, -0.8, 0.0]\n"
        "timeouts_ms:\n  bring_up: 60000\n  park: 60000\n"
        "hang:\n  shake_cycles: 2\n";
    ASSERT_TRUE(write_file_atomic(dir_ + "/unfurld.yaml", config));
  }

  void spawn_daemon(int listen_fd) {
    daemon_ = spawn_unfurld(bin_ + "/unfurld", dir_ + "/unfurld.yaml", listen_fd, dir_ + "/notify",
                            dir_ + "/unfurld.log");
    ASSERT_GT(daemon_, 0);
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

  // A run with the real steps: the head finds the heap, an arm picks the towel up (the world's
  // truth says a gripper holds garment vertices), then a cancel mid-run parks the arms (the
  // truth's gripper positions are the park pose's) and the run is recorded as cancelled.
  ASSERT_EQ(run_tool({ctl, "--socket", control, "start", "--article", "hand_towel"}).exit_code, 0);
  ASSERT_TRUE(wait_for_notification("LowestPointRegrasp", 60'000))
      << "the run never got past PickUp";
  const auto read_truth = [&] {
    auto text = read_file(dir_ + "/truth.json");
    return nlohmann::json::parse(text ? *text : std::string("{}"), nullptr, false);
  };
  auto truth = read_truth();
  ASSERT_FALSE(truth.is_discarded());
  EXPECT_TRUE(!truth["held"]["left"].empty() || !truth["held"]["right"].empty()) << truth.dump();
  // The hang was shaken (hang.shake_cycles above) through the drives, and still held after it.
  const auto log = read_file(dir_ + "/unfurld.log");
  ASSERT_TRUE(log);
  EXPECT_NE(log->find("shaking the hang: 2 cycles"), std::string::npos) << *log;
  EXPECT_EQ(log->find("no shake"), std::string::npos) << *log;
  ASSERT_EQ(run_tool({ctl, "--socket", control, "cancel"}).exit_code, 0);
  ASSERT_TRUE(wait_for_notification("STATUS=idle", 60'000)) << "the run never ended";
  ToolResult listed = run_tool({ctl, "--socket", control, "--json", "runs", "--last", "1"});
  ASSERT_EQ(listed.exit_code, 0);
  auto last = nlohmann::json::parse(listed.out, nullptr, false);
  ASSERT_FALSE(last.is_discarded()) << listed.out;
  ASSERT_EQ(last["runs"].size(), 1u);
  EXPECT_EQ(last["runs"][0]["id"], "run-000002");
  EXPECT_EQ(last["runs"][0]["result"], "cancelled") << last.dump();
  auto loaded = robot::load_robot_model(source_ + "/firmware-config/pr2.yaml");
  ASSERT_TRUE(loaded) << loaded.error().message;
  // The pick-up backed the base off the table (unfurld.yaml's default hang), where it parks.
  const auto robot = loaded->with_base_travel(HangConfig{}.base_travel_m);
  const robot::ArmJoints left_park{0.6, 1.0, 1.5, -1.8, 0.0, -0.8, 0.0};
  const robot::ArmJoints right_park{-0.6, 1.0, -1.5, -1.8, 0.0, -0.8, 0.0};
  // The truth file is rewritten at least once a simulated second.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  truth = read_truth();
  ASSERT_FALSE(truth.is_discarded());
  for (auto [name, side, q] : {std::tuple{"left", robot::Side::left, left_park},
                               std::tuple{"right", robot::Side::right, right_park}}) {
    const Eigen::Vector3d park = robot.tool_pose(side, q).translation();
    const auto& at = truth["gripper_position_m"][name];
    ASSERT_EQ(at.size(), 3u) << truth.dump();
    const Eigen::Vector3d there(at[0].get<double>(), at[1].get<double>(), at[2].get<double>());
    EXPECT_LT((there - park).norm(), 0.02) << name << " gripper not parked: " << truth.dump();
  }

  // estop: the frame reaches the drives at once, which report the latch back.
  ASSERT_EQ(run_tool({ctl, "--socket", control, "estop"}).exit_code, 0);
  bool latched = false;
  std::string last_status;
  for (int k = 0; k < 100 && !latched; ++k) {
    ToolResult s = run_tool({ctl, "--socket", control, "--json", "status"});
    last_status = s.out;
    auto j = nlohmann::json::parse(s.out, nullptr, false);
    latched =
        !j.is_discarded() && j["estop_latched"] == true &&
        j["health"]["devices"]["left arm"].get<std::string>().find("e-stop") != std::string::npos;
    if (!latched) std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  EXPECT_TRUE(latched) << "the drives never reported the e-stop latch: " << last_status;

  ASSERT_EQ(kill(daemon_, SIGTERM), 0);
  EXPECT_TRUE(wait_for_notification("STOPPING=1", 10'000));
  int exit_status = 0;
  ASSERT_EQ(waitpid(daemon_, &exit_status, 0), daemon_);
  daemon_ = -1;
  EXPECT_TRUE(WIFEXITED(exit_status) && WEXITSTATUS(exit_status) == 0) << exit_status;
}

// Before any hardware: a bad configuration, or a passed socket that is not a listening UNIX
// stream socket, ends unfurld with status 1 and a message that says what was wrong.
TEST(UnfurldStartUp, RefusesABadConfigAndAWrongActivationSocket) {
  char pattern[] = "/tmp/unfurld-bad-XXXXXX";
  ASSERT_TRUE(mkdtemp(pattern));
  const std::string dir = pattern;
  const std::string source = env_or("UNFURL_SOURCE_DIR", ".");
  const std::string binary = env_or("UNFURL_BIN", "build/bin") + "/unfurld";
  auto log_of = [&] {
    auto text = read_file(dir + "/unfurld.log");
    return text ? *text : std::string();
  };
  const int dgram = bound_socket(dir + "/dgram.sock", SOCK_DGRAM);
  ASSERT_GE(dgram, 0);

  ASSERT_TRUE(write_file_atomic(dir + "/bad.yaml", "control:\n  socket: 7\nstate_dir: [\n"));
  pid_t pid =
      spawn_unfurld(binary, dir + "/bad.yaml", dgram, dir + "/notify", dir + "/unfurld.log");
  ASSERT_GT(pid, 0);
  EXPECT_EQ(exit_code_of(pid), 1);
  EXPECT_NE(log_of().find("bad.yaml:"), std::string::npos) << log_of();

  // A good configuration, but what is passed at fd 3 is a datagram socket.
  auto shipped = read_file(source + "/firmware-config/unfurld.yaml");
  ASSERT_TRUE(shipped);
  std::string config = *shipped;
  const std::string state = "state_dir: /var/lib/unfurld";
  config.replace(config.find(state), state.size(), "state_dir: " + dir + "/state");
  for (const char* relative : {"robot_model: ", "garments_dir: ", "tables_dir: ",
                               "camera_calibration: ", "planner_config: "}) {
    const size_t at = config.find(relative);
    ASSERT_NE(at, std::string::npos);
    config.insert(at + std::strlen(relative), source + "/firmware-config/");
  }
  ASSERT_TRUE(write_file_atomic(dir + "/good.yaml", config));
  pid = spawn_unfurld(binary, dir + "/good.yaml", dgram, dir + "/notify", dir + "/unfurld.log");
  ASSERT_GT(pid, 0);
  EXPECT_EQ(exit_code_of(pid), 1);
  EXPECT_NE(log_of().find("not a listening UNIX stream socket"), std::string::npos) << log_of();
  close(dgram);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace unfurl::daemon
