// The daemon side against the drive emulator in another process over the loopback bus, as
// unfurld runs against unfurl-world: commands become joint states within a deadline, and a
// killed drive process becomes a fault, not a hang.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "unfurl/hw/can_arm.hpp"
#include "unfurl/hw/can_bus.hpp"
#include "unfurl/hw/can_gripper.hpp"
#include "unfurl/hw/drive_emulator.hpp"
#include "unfurl/hw/loopback_transport.hpp"

namespace unfurl::hw {
namespace {

// The child: connects to the bus and serves the drives until the bus goes away.
[[noreturn]] void run_drives(const std::string& path) {
  auto transport = LoopbackTransport::connect(path);
  if (!transport) _exit(2);
  DriveEmulator drives;
  drives.set_gripper_state(Side::left, 0.03, 0, false);
  const Status served =
      serve_drive_emulator(drives, **transport, steady_now_ns, [] { return true; });
  _exit(served ? 0 : 3);
}

template <class Predicate>
bool wait_until(Predicate done, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return done();
}

TEST(DriveProcess, CommandsBecomeJointStatesAndAKilledDriveProcessIsAFault) {
  char dir_pattern[] = "/tmp/unfurl-drives-XXXXXX";
  ASSERT_TRUE(mkdtemp(dir_pattern));
  const std::string path = std::string(dir_pattern) + "/can.sock";
  auto server = LoopbackServer::listen(path);
  ASSERT_TRUE(server) << server.error().message;

  // Fork before this process starts any thread.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) run_drives(path);

  auto transport = server->accept(5000);
  ASSERT_TRUE(transport) << transport.error().message;
  CanBus bus(std::move(*transport), CanBusOptions{10, 100});
  ASSERT_TRUE(bus.start());
  CanArm arm(bus, "left arm", CanArm::arm_nodes(Side::left),
             std::vector<JointLimits>(kArmJointCount, JointLimits{-2, 2, 3, 30}));
  CanGripper gripper(bus, "left gripper", kLeftGripperNode);
  ASSERT_TRUE(arm.configure());
  ASSERT_TRUE(arm.activate());
  ASSERT_TRUE(gripper.configure());
  ASSERT_TRUE(gripper.activate());

  ASSERT_TRUE(wait_until(
      [&] {
        auto state = arm.joint_states();
        return state && (state->joints[0].status & kJointEnabled);
      },
      3000))
      << "drives never reported enabled";
  const std::vector<double> target = {0.3, -0.3, 0.2, -0.2, 0.1, -0.1, 0.05};
  ASSERT_TRUE(arm.set_joint_targets(target, std::vector<double>(kArmJointCount, 3.0)));
  // 0.3 rad at 3 rad/s takes 0.1 s; allow a loaded machine 3 s.
  const bool reached = wait_until(
      [&] {
        auto state = arm.joint_states();
        if (!state) return false;
        for (int j = 0; j < kArmJointCount; ++j)
          if (std::abs(state->joints[j].position_rad - target[j]) > 1e-6) return false;
        return true;
      },
      3000);
  EXPECT_TRUE(reached) << "joint states did not reach the target within 3 s";
  auto grip = gripper.state();
  ASSERT_TRUE(grip) << grip.error().message;
  EXPECT_EQ(grip->opening_m, 0.03);
  EXPECT_TRUE(arm.health()) << arm.health().error().message;

  // A stalled drive process: its reports stop, and past the 100 ms deadline that is a fault.
  ASSERT_EQ(kill(child, SIGSTOP), 0);
  ASSERT_TRUE(wait_until([&] { return !arm.health().ok(); }, 2000)) << "no fault while stopped";
  const std::string stalled = arm.health().error().message;
  EXPECT_NE(stalled.find("no state report for"), std::string::npos) << stalled;
  EXPECT_FALSE(arm.joint_states());
  ASSERT_EQ(kill(child, SIGCONT), 0);
  EXPECT_TRUE(wait_until([&] { return arm.health().ok(); }, 2000))
      << "no recovery after the drives resumed: " << arm.health().error().message;

  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  const auto killed_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(wait_until([&] { return !arm.health().ok(); }, 2000))
      << "no fault 2 s after the kill";
  const auto noticed_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                              std::chrono::steady_clock::now() - killed_at)
                              .count();
  const std::string why = arm.health().error().message;
  EXPECT_NE(why.find("peer closed"), std::string::npos) << why;
  EXPECT_LT(noticed_ms, 1000) << why;
  EXPECT_FALSE(arm.joint_states());
  EXPECT_FALSE(gripper.health());
  EXPECT_FALSE(arm.set_joint_targets(target, std::vector<double>(kArmJointCount, 1.0)));
  bus.stop();  // returns: the bus thread ended on the failure, it does not hang
  std::filesystem::remove_all(dir_pattern);
}

}  // namespace
}  // namespace unfurl::hw
