// CanBus, CanArm and CanGripper against a hand-driven peer with an injected clock (no threads).
#include "unfurl/hw/can_bus.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "unfurl/hw/can_arm.hpp"
#include "unfurl/hw/can_gripper.hpp"
#include "unfurl/hw/drive_emulator.hpp"
#include "unfurl/hw/loopback_transport.hpp"

namespace unfurl::hw {
namespace {

constexpr int64_t kMs = 1'000'000;

struct Rig {
  int64_t now_ns = 1'000 * kMs;
  std::unique_ptr<LoopbackTransport> drives_end;
  std::unique_ptr<CanBus> bus;

  Rig() {
    auto pair = LoopbackTransport::pair();
    EXPECT_TRUE(pair);
    drives_end = std::move(pair->second);
    bus = std::make_unique<CanBus>(std::move(pair->first), CanBusOptions{10, 100},
                                   [this] { return now_ns; });
  }
  void report(const Message& message) { ASSERT_TRUE(drives_end->send(*encode(message))); }
  // What the bus sent since the last call.
  std::vector<Message> bus_sent() {
    std::vector<Message> out;
    while (true) {
      auto frame = drives_end->receive(0);
      EXPECT_TRUE(frame);
      if (!frame || !*frame) return out;
      auto message = decode(**frame);
      EXPECT_TRUE(message) << message.error().message;
      if (message) out.push_back(*message);
    }
  }
};

TEST(CanBus, SendsOneHeartbeatPerPeriodWithARisingCounter) {
  Rig rig;
  for (int ms = 0; ms < 100; ++ms) {
    ASSERT_TRUE(rig.bus->run_once(0));
    rig.now_ns += kMs;
  }
  const auto sent = rig.bus_sent();
  ASSERT_EQ(sent.size(), 10u);
  for (size_t i = 0; i < sent.size(); ++i) EXPECT_EQ(std::get<Heartbeat>(sent[i]).counter, i);
}

TEST(CanBus, AWatchedDriveSilentPastItsDeadlineIsAFault) {
  Rig rig;
  const uint8_t node = 5;
  rig.bus->watch(node);
  EXPECT_TRUE(rig.bus->node_health(node)) << "not yet due";
  EXPECT_FALSE(rig.bus->report_status(node));  // nothing to read yet
  rig.now_ns += 101 * kMs;
  ASSERT_FALSE(rig.bus->node_health(node));
  EXPECT_NE(rig.bus->node_health(node).error().message.find("left arm joint 4"), std::string::npos);

  rig.report(JointState{node, 0.5, 0, 0, kJointEnabled});
  ASSERT_TRUE(rig.bus->run_once(0));
  EXPECT_TRUE(rig.bus->node_health(node));
  ASSERT_TRUE(rig.bus->joint_report(node));
  EXPECT_EQ(rig.bus->joint_report(node)->state.position_rad, 0.5);
  rig.now_ns += 150 * kMs;
  const Status late = rig.bus->node_health(node);
  ASSERT_FALSE(late);
  EXPECT_NE(late.error().message.find("no state report for 150 ms (deadline 100 ms)"),
            std::string::npos)
      << late.error().message;
  rig.bus->unwatch(node);
  EXPECT_TRUE(rig.bus->node_health(node)) << "unwatched drives have no deadline";
}

TEST(CanBus, DriveFaultsAndFaultedStatusAreReportedUntilCleared) {
  Rig rig;
  rig.report(JointState{3, 0, 0, 0, kJointEnabled});
  rig.report(DriveFault{3, FaultCode::over_temperature, true, 0});
  ASSERT_TRUE(rig.bus->run_once(0));
  Status health = rig.bus->node_health(3);
  ASSERT_FALSE(health);
  EXPECT_NE(health.error().message.find("over temperature"), std::string::npos);
  rig.report(DriveFault{3, FaultCode::over_temperature, false, 0});
  ASSERT_TRUE(rig.bus->run_once(0));
  EXPECT_TRUE(rig.bus->node_health(3));
  rig.report(JointState{3, 0, 0, 0, kJointFaulted | kJointEStopLatched});
  ASSERT_TRUE(rig.bus->run_once(0));
  health = rig.bus->node_health(3);
  ASSERT_FALSE(health);
  EXPECT_NE(health.error().message.find("e-stop latched"), std::string::npos);
}

TEST(CanBus, EStopGoesOutAtOnceAndMalformedReportsAreCounted) {
  Rig rig;
  ASSERT_TRUE(rig.bus->estop(EStopSource::operator_button));
  auto sent = rig.bus_sent();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_EQ(std::get<EStop>(sent[0]).source, EStopSource::operator_button);
  ASSERT_TRUE(rig.bus->reset_estop());
  sent = rig.bus_sent();
  ASSERT_EQ(sent.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<EStopReset>(sent[0]));

  CanFrame truncated = *encode(JointState{3, 0, 0, 0, 0});
  truncated.len = 2;
  ASSERT_TRUE(rig.drives_end->send(truncated));
  ASSERT_TRUE(rig.bus->run_once(0));
  EXPECT_EQ(rig.bus->malformed_frames(), 1u);
  EXPECT_NE(rig.bus->last_malformed().find("truncated"), std::string::npos);
}

TEST(CanBus, AClosedPeerIsALatchedFaultOfEveryDrive) {
  Rig rig;
  rig.bus->watch(2);
  rig.drives_end.reset();
  ASSERT_FALSE(rig.bus->run_once(10));
  EXPECT_FALSE(rig.bus->bus_health());
  const Status health = rig.bus->node_health(2);
  ASSERT_FALSE(health);
  EXPECT_NE(health.error().message.find("bus failed"), std::string::npos) << health.error().message;
  EXPECT_FALSE(rig.bus->run_once(0)) << "the failure is latched";
}

std::vector<JointLimits> arm_limits() {
  return std::vector<JointLimits>(kArmJointCount, JointLimits{-1, 1, 2, 30});
}

TEST(CanArm, LifecycleCallsInTheWrongOrderAreRefused) {
  Rig rig;
  CanArm arm(*rig.bus, "left arm", CanArm::arm_nodes(Side::left), arm_limits());
  const std::vector<double> zero(kArmJointCount, 0.0), speed(kArmJointCount, 1.0);
  Status early = arm.set_joint_targets(zero, speed);
  ASSERT_FALSE(early);
  EXPECT_EQ(early.error().message, "left arm: set_joint_targets: not active (state unconfigured)");
  EXPECT_FALSE(arm.joint_states());
  EXPECT_FALSE(arm.activate());
  EXPECT_FALSE(arm.deactivate());
  ASSERT_TRUE(arm.configure());
  EXPECT_FALSE(arm.configure());
  EXPECT_FALSE(arm.deactivate());
  EXPECT_EQ(arm.lifecycle_state(), LifecycleState::inactive);
  ASSERT_TRUE(arm.activate());
  EXPECT_FALSE(arm.activate());
  ASSERT_TRUE(arm.deactivate());
  EXPECT_FALSE(arm.set_joint_targets(zero, speed));
}

TEST(CanArm, ConfigureChecksNodesAndLimits) {
  Rig rig;
  CanArm short_limits(*rig.bus, "a", CanArm::arm_nodes(Side::left), {JointLimits{}});
  EXPECT_NE(short_limits.configure().error().message.find("1 joint limits for 7 joints"),
            std::string::npos);
  CanArm gripper_as_joint(*rig.bus, "b", {kLeftGripperNode}, {JointLimits{}});
  EXPECT_FALSE(gripper_as_joint.configure());
  CanArm inverted(*rig.bus, "c", {1}, {JointLimits{1, -1, 1, 1}});
  EXPECT_FALSE(inverted.configure());
}

TEST(CanArm, SendsTargetsWithinLimitsAndRefusesTheRestWhole) {
  Rig rig;
  CanArm arm(*rig.bus, "right arm", CanArm::arm_nodes(Side::right), arm_limits());
  ASSERT_TRUE(arm.configure());
  ASSERT_TRUE(arm.activate());
  std::vector<double> target = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
  const std::vector<double> speed(kArmJointCount, 1.5);
  ASSERT_TRUE(arm.set_joint_targets(target, speed));
  const auto sent = rig.bus_sent();
  ASSERT_EQ(sent.size(), 7u);
  for (int j = 0; j < kArmJointCount; ++j) {
    const auto& t = std::get<JointTarget>(sent[j]);
    EXPECT_EQ(t.node, arm_joint_node(Side::right, j));
    EXPECT_EQ(t.position_rad, target[j]);
    EXPECT_EQ(t.velocity_limit_rad_s, 1.5);
  }
  target[4] = 1.5;
  const Status refused = arm.set_joint_targets(target, speed);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("joint 4 (right arm joint 4): target 1.5 rad outside"),
            std::string::npos)
      << refused.error().message;
  EXPECT_TRUE(rig.bus_sent().empty());
  target[4] = std::nan("");
  EXPECT_FALSE(arm.set_joint_targets(target, speed));
}

TEST(CanArm, JointStatesNeedEveryJointsReportAndGoStaleAfterTheDeadline) {
  Rig rig;
  CanArm head(*rig.bus, "head", CanArm::head_nodes(),
              std::vector<JointLimits>(2, JointLimits{-1, 1, 1, 10}));
  ASSERT_TRUE(head.configure());
  ASSERT_TRUE(head.activate());
  EXPECT_TRUE(head.health());
  rig.report(JointState{kHeadPanNode, 0.25, 0, 0, kJointEnabled});
  ASSERT_TRUE(rig.bus->run_once(0));
  auto partial = head.joint_states();
  ASSERT_FALSE(partial);
  EXPECT_NE(partial.error().message.find("head tilt"), std::string::npos);
  rig.report(JointState{kHeadTiltNode, -0.5, 0, 0, kJointEnabled});
  ASSERT_TRUE(rig.bus->run_once(0));
  auto state = head.joint_states();
  ASSERT_TRUE(state) << state.error().message;
  EXPECT_EQ(state->joints[0].position_rad, 0.25);
  EXPECT_EQ(state->joints[1].position_rad, -0.5);
  rig.now_ns += 200 * kMs;
  EXPECT_FALSE(head.joint_states());
  EXPECT_FALSE(head.health());
}

TEST(CanGripper, OpenCloseAndHoldingState) {
  Rig rig;
  CanGripper gripper(*rig.bus, "left gripper", kLeftGripperNode, 80);
  EXPECT_FALSE(gripper.close(20));
  ASSERT_TRUE(gripper.configure());
  ASSERT_TRUE(gripper.activate());
  ASSERT_TRUE(gripper.close(20));
  EXPECT_FALSE(gripper.close(90)) << "above the configured maximum";
  EXPECT_FALSE(gripper.close(0));
  ASSERT_TRUE(gripper.open());
  const auto sent = rig.bus_sent();
  ASSERT_EQ(sent.size(), 2u);
  EXPECT_EQ(std::get<GripperCommand>(sent[0]).action, GripperAction::close);
  EXPECT_EQ(std::get<GripperCommand>(sent[0]).force_n, 20);
  EXPECT_EQ(std::get<GripperCommand>(sent[1]).action, GripperAction::open);
  rig.report(GripperState{kLeftGripperNode, 0.015, 19.5, kGripperHolding | kGripperClosing});
  ASSERT_TRUE(rig.bus->run_once(0));
  auto state = gripper.state();
  ASSERT_TRUE(state) << state.error().message;
  EXPECT_TRUE(state->holding);
  EXPECT_TRUE(state->closing);
  EXPECT_EQ(state->opening_m, 0.015);
  CanGripper wrong_node(*rig.bus, "x", 3);
  EXPECT_FALSE(wrong_node.configure());
}

// The world's way of running the drives (pump_drive_emulator in its own loop) and the daemon's
// bus on one shared, hand-advanced clock: the whole exchange is deterministic, so positions are
// exact functions of time.
TEST(CanBus, LockstepWithPumpedDrivesIsDeterministic) {
  auto run = [](int steps_ms) {
    Rig rig;
    DriveEmulator drives;
    CanArm arm(*rig.bus, "left arm", CanArm::arm_nodes(Side::left), arm_limits());
    EXPECT_TRUE(arm.configure());
    EXPECT_TRUE(arm.activate());
    std::vector<double> trace;
    for (int ms = 0; ms < steps_ms; ++ms) {
      EXPECT_TRUE(rig.bus->run_once(0));
      EXPECT_TRUE(pump_drive_emulator(drives, *rig.drives_end, rig.now_ns));
      if (ms == 20) {
        EXPECT_TRUE(arm.set_joint_targets(std::vector<double>(kArmJointCount, 0.5),
                                          std::vector<double>(kArmJointCount, 1.0)));
      }
      if (auto state = arm.joint_states()) trace.push_back(state->joints[3].position_rad);
      rig.now_ns += kMs;
    }
    EXPECT_EQ(drives.arm_positions(Side::left)[3], drives.joint_position(kLeftArmFirstNode + 3));
    return std::pair{trace, drives.arm_positions(Side::left)};
  };
  const auto [trace, final_positions] = run(700);
  const auto [trace_again, final_again] = run(700);
  EXPECT_EQ(trace, trace_again);
  EXPECT_EQ(final_positions, final_again);
  for (double p : final_positions) EXPECT_EQ(p, 0.5);
  // Targets sent at 20 ms reach the drives at the next pump; 1 rad/s for 0.5 rad is 500 ms.
  ASSERT_GT(trace.size(), 300u);
  EXPECT_NEAR(trace[300], std::min(0.5, (300 - 21) * 1e-3), 0.011);
}

}  // namespace
}  // namespace unfurl::hw
