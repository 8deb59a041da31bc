// The hardware-in-the-loop arrangement (issue #3): `unfurl-world serve` in its own process, driven
// through the same hw drivers the daemon uses — CAN over the loopback socket, frames over the
// camera socket — with the ground truth read from its separate file.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/hw/camera_stream.hpp"
#include "unfurl/hw/can_arm.hpp"
#include "unfurl/hw/can_bus.hpp"
#include "unfurl/hw/can_gripper.hpp"
#include "unfurl/hw/loopback_transport.hpp"
#include "unfurl/robot/robot_model.hpp"

extern char** environ;

namespace unfurl::world {
namespace {

std::string env_or(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value ? value : fallback;
}

template <class Predicate>
bool wait_until(Predicate done, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

// Reads one line from `fd` within `timeout_ms` (the world prints its ready line after crumpling).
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

class ServedWorldTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/unfurl-world-XXXXXX";
    ASSERT_TRUE(mkdtemp(pattern));
    dir_ = pattern;
    const std::string source = env_or("UNFURL_SOURCE_DIR", ".");
    const std::string binary = env_or("UNFURL_BIN", "build/bin") + "/unfurl-world";
    int out[2];
    ASSERT_EQ(pipe(out), 0);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    std::vector<std::string> args = {binary,          "serve",
                                     "--garment",     source + "/garments/test/hand_towel.yaml",
                                     "--seed",        "4",
                                     "--bus",         dir_ + "/can.sock",
                                     "--camera",      dir_ + "/camera.sock",
                                     "--truth",       dir_ + "/truth.json",
                                     "--robot",       source + "/firmware-config/pr2.yaml",
                                     "--calibration", source + "/firmware-config/camera.yaml"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ASSERT_EQ(posix_spawn(&child_, binary.c_str(), &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    close(out[1]);
    const std::string ready = read_line(out[0], 60'000);
    close(out[0]);
    ASSERT_NE(ready.find("\"ready\":true"), std::string::npos) << "no ready line: " << ready;
  }
  void TearDown() override {
    if (child_ > 0) {
      kill(child_, SIGTERM);
      int status = 0;
      waitpid(child_, &status, 0);
    }
  }

  std::string dir_;
  pid_t child_ = -1;
};

TEST_F(ServedWorldTest, DrivesCamerasAndGrippersAnswerOverTheLoopbackTransports) {
  auto robot =
      robot::load_robot_model(env_or("UNFURL_SOURCE_DIR", ".") + "/firmware-config/pr2.yaml");
  ASSERT_TRUE(robot) << robot.error().message;
  auto transport = hw::LoopbackTransport::connect(dir_ + "/can.sock");
  ASSERT_TRUE(transport) << transport.error().message;
  hw::CanBus bus(std::move(*transport), hw::CanBusOptions{10, 500});
  ASSERT_TRUE(bus.start());
  hw::CanArm arm(bus, "left arm", hw::CanArm::arm_nodes(hw::Side::left),
                 std::vector<hw::JointLimits>(hw::kArmJointCount, hw::JointLimits{-3, 3, 1, 30}));
  hw::CanGripper gripper(bus, "left gripper", hw::kLeftGripperNode);
  ASSERT_TRUE(arm.configure() && arm.activate());
  ASSERT_TRUE(gripper.configure() && gripper.activate());

  // Joint targets become joint states, at the drives' pace.
  const std::vector<double> target = {0.3, 0.4, 0.0, -1.0, 0.0, -0.5, 0.0};
  ASSERT_TRUE(wait_until([&] { return arm.joint_states().ok(); }, 5000)) << "no joint states";
  ASSERT_TRUE(arm.set_joint_targets(target, std::vector<double>(hw::kArmJointCount, 1.0)));
  robot::ArmJoints reached;
  ASSERT_TRUE(wait_until(
      [&] {
        auto state = arm.joint_states();
        if (!state) return false;
        for (int j = 0; j < hw::kArmJointCount; ++j) {
          reached[j] = state->joints[j].position_rad;
          if (std::abs(reached[j] - target[j]) > 1e-3) return false;
        }
        return true;
      },
      10'000))
      << "the emulated arm never reached its target";

  // Holding nothing, the joints report only their current noise (0.03 N·m): no cloth pulls.
  {
    auto state = arm.joint_states();
    ASSERT_TRUE(state) << state.error().message;
    double largest_nm = 0;
    for (const auto& joint : state->joints)
      largest_nm = std::max(largest_nm, std::abs(joint.effort_nm));
    EXPECT_LT(largest_nm, 0.2);
  }

  // Closing in the air catches nothing, and the gripper drive says so.
  ASSERT_TRUE(gripper.close(30.0));
  ASSERT_TRUE(wait_until(
      [&] {
        auto state = gripper.state();
        return state && state->opening_m < 0.01;
      },
      3000));
  EXPECT_FALSE(gripper.state()->holding);

  // The ground truth (separate file) has the gripper where the robot's kinematics put it.
  const Eigen::Vector3d expected = robot->tool_pose(robot::Side::left, reached).translation();
  ASSERT_TRUE(wait_until(
      [&] {
        auto text = read_file(dir_ + "/truth.json");
        if (!text) return false;
        auto truth = nlohmann::json::parse(*text, nullptr, false);
        if (truth.is_discarded()) return false;
        const auto& p = truth["gripper_position_m"]["left"];
        const Eigen::Vector3d got(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
        return (got - expected).norm() < 1e-3 && truth["held"]["left"].empty();
      },
      3000))
      << "truth does not show the left gripper at FK of its joints, empty";

  // The head cameras stream frame pairs of the calibrated size.
  auto camera = hw::CameraStreamReceiver::connect(dir_ + "/camera.sock");
  ASSERT_TRUE(camera) << camera.error().message;
  auto frame = camera->receive(5000);
  ASSERT_TRUE(frame) << frame.error().message;
  ASSERT_TRUE(frame->has_value()) << "no camera frame within 5 s";
  EXPECT_EQ((*frame)->left.width, 640);
  EXPECT_EQ((*frame)->left.height, 480);
  EXPECT_NE((*frame)->left.bgr, (*frame)->right.bgr);
  auto next = camera->receive(5000);
  ASSERT_TRUE(next && next->has_value());
  EXPECT_GT((*next)->sequence, (*frame)->sequence);
  EXPECT_TRUE(arm.health()) << arm.health().error().message;

  // A killed world is a fault on the daemon's side within its deadline, not a hang.
  ASSERT_EQ(kill(child_, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child_, &status, 0), child_);
  child_ = -1;
  EXPECT_TRUE(wait_until([&] { return !arm.health().ok(); }, 2000))
      << "no fault 2 s after the world was killed";
  bus.stop();
}

}  // namespace
}  // namespace unfurl::world
