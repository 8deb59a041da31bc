#include "unfurl/hw/drive_emulator.hpp"

#include <gtest/gtest.h>

namespace unfurl::hw {
namespace {

constexpr int64_t kMs = 1'000'000;

// Steps the emulator in 1 ms ticks, sending heartbeats every 10 ms while `heartbeats` is on, and
// keeps every frame it sent.
struct Bench {
  explicit Bench(const DriveEmulatorOptions& options = {}) : drives(options) {}
  DriveEmulator drives;
  int64_t now_ns = 0;
  bool heartbeats = true;
  uint32_t counter = 0;
  std::vector<Message> sent;

  Status send(const Message& message) {
    auto frame = encode(message);
    EXPECT_TRUE(frame) << frame.error().message;
    return drives.handle(*frame, now_ns);
  }
  void run_ms(int ms) {
    for (int i = 0; i < ms; ++i) {
      if (heartbeats && now_ns % (10 * kMs) == 0) {
        EXPECT_TRUE(send(Heartbeat{counter++}));
      }
      drives.tick(now_ns);
      for (const CanFrame& frame : drives.take_outgoing()) {
        auto message = decode(frame);
        ASSERT_TRUE(message) << message.error().message;
        sent.push_back(*message);
      }
      now_ns += kMs;
    }
  }
  std::vector<DriveFault> faults() const {
    std::vector<DriveFault> out;
    for (const Message& m : sent)
      if (auto* f = std::get_if<DriveFault>(&m)) out.push_back(*f);
    return out;
  }
  std::optional<JointState> last_state(uint8_t node) const {
    for (auto it = sent.rbegin(); it != sent.rend(); ++it)
      if (auto* s = std::get_if<JointState>(&*it); s && s->node == node) return *s;
    return std::nullopt;
  }
};

const uint8_t kElbow = arm_joint_node(Side::left, 3);

TEST(DriveEmulator, IgnoresTargetsBeforeTheFirstHeartbeat) {
  Bench bench;
  bench.heartbeats = false;
  EXPECT_TRUE(bench.send(JointTarget{kElbow, 1.0, 1.0, 1}));
  bench.run_ms(500);
  EXPECT_FALSE(bench.drives.enabled());
  EXPECT_EQ(bench.drives.joint_position(kElbow), 0.0);
  ASSERT_TRUE(bench.last_state(kElbow));
  EXPECT_FALSE(bench.last_state(kElbow)->status & kJointEnabled);
}

TEST(DriveEmulator, MovesTowardTheTargetAtTheVelocityLimitAndStops) {
  Bench bench;
  bench.run_ms(1);
  ASSERT_TRUE(bench.send(JointTarget{kElbow, 1.0, 0.5, 1}));
  bench.run_ms(1000);
  EXPECT_NEAR(bench.drives.joint_position(kElbow), 0.5, 1e-9);
  ASSERT_TRUE(bench.last_state(kElbow));
  EXPECT_NEAR(bench.last_state(kElbow)->velocity_rad_s, 0.5, 1e-3);
  bench.run_ms(1100);
  EXPECT_EQ(bench.drives.joint_position(kElbow), 1.0);
  EXPECT_EQ(bench.drives.arm_positions(Side::left)[3], 1.0);
  EXPECT_EQ(bench.drives.arm_positions(Side::right)[3], 0.0);
  const auto state = bench.last_state(kElbow);
  EXPECT_EQ(state->velocity_rad_s, 0.0);
  EXPECT_TRUE(state->status & kJointAtTarget);
  EXPECT_TRUE(state->status & kJointEnabled);
}

TEST(DriveEmulator, TheBaseTravelIsAJointDriveOfItsOwn) {
  DriveEmulatorOptions options;
  options.limits[joint_slot(kBaseTravelNode)] = DriveJointLimits{-0.6, 0.0, 0.3};
  Bench bench(options);
  bench.run_ms(1);
  EXPECT_FALSE(bench.send(JointTarget{kBaseTravelNode, 0.2, 0.1, 1}));  // forward into the table
  ASSERT_TRUE(bench.send(JointTarget{kBaseTravelNode, -0.5, 0.25, 2}));
  bench.run_ms(1000);
  EXPECT_NEAR(bench.drives.base_travel_m(), -0.25, 1e-9);
  EXPECT_EQ(bench.drives.joint_position(kBaseTravelNode), bench.drives.base_travel_m());
  EXPECT_EQ(bench.drives.head_positions()[1], 0.0);  // its own slot, not the head's
  EXPECT_EQ(bench.drives.arm_positions(Side::left)[0], 0.0);
  bench.run_ms(1100);
  EXPECT_EQ(bench.drives.base_travel_m(), -0.5);
  ASSERT_TRUE(bench.last_state(kBaseTravelNode));
  EXPECT_TRUE(bench.last_state(kBaseTravelNode)->status & kJointAtTarget);
}

TEST(DriveEmulator, TheBaseDrivesSidewaysOnADriveOfItsOwn) {
  DriveEmulatorOptions options;
  options.limits[joint_slot(kBaseLateralNode)] = DriveJointLimits{-0.9, 0.9, 0.3};
  Bench bench(options);
  bench.run_ms(1);
  EXPECT_FALSE(bench.send(JointTarget{kBaseLateralNode, 1.0, 0.1, 1}));  // past its limit
  ASSERT_TRUE(bench.send(JointTarget{kBaseLateralNode, 0.6, 0.3, 2}));
  bench.run_ms(1000);
  EXPECT_NEAR(bench.drives.base_lateral_m(), 0.3, 1e-9);
  EXPECT_EQ(bench.drives.base_travel_m(), 0.0);  // not the travel's slot
  EXPECT_EQ(joint_slot(kBaseLateralNode), kJointNodeCount - 1);
  EXPECT_NE(joint_slot(kBaseLateralNode), joint_slot(kBaseTravelNode));
  bench.run_ms(1100);
  EXPECT_EQ(bench.drives.base_lateral_m(), 0.6);
  ASSERT_TRUE(bench.last_state(kBaseLateralNode));
  EXPECT_TRUE(bench.last_state(kBaseLateralNode)->status & kJointAtTarget);
}

TEST(DriveEmulator, ReportsEveryDriveAtTheStatePeriod) {
  Bench bench;
  bench.run_ms(100);  // ticks at 0..99 ms: reports at 0, 10, ..., 90
  int elbow_reports = 0, gripper_reports = 0;
  for (const Message& m : bench.sent) {
    if (auto* s = std::get_if<JointState>(&m); s && s->node == kElbow) ++elbow_reports;
    if (auto* g = std::get_if<GripperState>(&m); g && g->node == kRightGripperNode)
      ++gripper_reports;
  }
  EXPECT_EQ(elbow_reports, 10);
  EXPECT_EQ(gripper_reports, 10);
}

TEST(DriveEmulator, HeartbeatTimeoutStopsAndHoldsUntilANewTarget) {
  Bench bench;
  bench.run_ms(1);
  ASSERT_TRUE(bench.send(JointTarget{kElbow, 2.0, 1.0, 1}));
  bench.run_ms(300);
  bench.heartbeats = false;
  const double when_stopped = bench.drives.joint_position(kElbow);
  bench.run_ms(99);  // last heartbeat at 300 ms; timeout is > 100 ms after it
  EXPECT_FALSE(bench.drives.heartbeat_lost());
  bench.run_ms(20);
  EXPECT_TRUE(bench.drives.heartbeat_lost());
  const double held = bench.drives.joint_position(kElbow);
  EXPECT_LT(held, when_stopped + 0.105);
  bench.run_ms(500);
  EXPECT_EQ(bench.drives.joint_position(kElbow), held);
  const auto state = bench.last_state(kElbow);
  EXPECT_TRUE(state->status & kJointFaulted);
  EXPECT_FALSE(state->status & kJointEnabled);
  int raised = 0;
  for (const DriveFault& f : bench.faults())
    if (f.code == FaultCode::heartbeat_lost && f.active) ++raised;
  EXPECT_EQ(raised, kLastNode);  // every drive, once

  EXPECT_TRUE(bench.send(JointTarget{kElbow, 0.0, 1.0, 2}));  // ignored while stopped
  bench.heartbeats = true;
  bench.run_ms(200);
  EXPECT_FALSE(bench.drives.heartbeat_lost());
  EXPECT_EQ(bench.drives.joint_position(kElbow), held) << "resumed a stale target";
  int cleared = 0;
  for (const DriveFault& f : bench.faults())
    if (f.code == FaultCode::heartbeat_lost && !f.active) ++cleared;
  EXPECT_EQ(cleared, kLastNode);
  ASSERT_TRUE(bench.send(JointTarget{kElbow, held + 0.1, 1.0, 3}));
  bench.run_ms(200);
  EXPECT_NEAR(bench.drives.joint_position(kElbow), held + 0.1, 1e-12);
}

TEST(DriveEmulator, EStopLatchesUntilResetWithTheKey) {
  Bench bench;
  bench.run_ms(1);
  ASSERT_TRUE(bench.send(JointTarget{kElbow, 1.0, 1.0, 1}));
  bench.run_ms(200);
  ASSERT_TRUE(bench.send(EStop{EStopSource::operator_button}));
  const double held = bench.drives.joint_position(kElbow);
  bench.run_ms(500);
  EXPECT_TRUE(bench.drives.estop_latched());
  EXPECT_EQ(bench.drives.joint_position(kElbow), held);
  EXPECT_TRUE(bench.last_state(kElbow)->status & kJointEStopLatched);
  EXPECT_TRUE(bench.send(JointTarget{kElbow, 0.0, 1.0, 2}));
  EXPECT_TRUE(bench.send(GripperCommand{kLeftGripperNode, GripperAction::open, 0, 1}));
  bench.run_ms(100);
  EXPECT_EQ(bench.drives.joint_position(kElbow), held);
  EXPECT_FALSE(bench.drives.gripper_command(Side::left));

  CanFrame wrong_key = *encode(EStopReset{});
  wrong_key.data[0] = 0x00;
  EXPECT_FALSE(bench.drives.handle(wrong_key, bench.now_ns));
  EXPECT_TRUE(bench.drives.estop_latched());

  ASSERT_TRUE(bench.send(EStopReset{}));
  EXPECT_FALSE(bench.drives.estop_latched());
  bench.run_ms(100);
  EXPECT_EQ(bench.drives.joint_position(kElbow), held) << "resumed the target from before";
  ASSERT_TRUE(bench.send(JointTarget{kElbow, 0.0, 1.0, 3}));
  bench.run_ms(1000);
  EXPECT_EQ(bench.drives.joint_position(kElbow), 0.0);
  int estop_raised = 0, estop_cleared = 0;
  for (const DriveFault& f : bench.faults())
    if (f.code == FaultCode::estop) ++(f.active ? estop_raised : estop_cleared);
  EXPECT_EQ(estop_raised, kLastNode);
  EXPECT_EQ(estop_cleared, kLastNode);
}

TEST(DriveEmulator, ADamagedEStopFrameStillStops) {
  Bench bench;
  bench.run_ms(10);
  CanFrame damaged;
  damaged.id = kEStopId;
  damaged.len = 0;
  EXPECT_FALSE(bench.drives.handle(damaged, bench.now_ns));  // not a valid message...
  EXPECT_TRUE(bench.drives.estop_latched());                 // ...but it stops
}

TEST(DriveEmulator, RefusesTargetsBeyondItsLimitsAndKeepsThePreviousOne) {
  DriveEmulatorOptions options;
  options.limits[joint_slot(kElbow)] = DriveJointLimits{-2.0, 0.5, 2.0};
  Bench bench(options);
  bench.run_ms(1);
  ASSERT_TRUE(bench.send(JointTarget{kElbow, 0.3, 1.0, 1}));
  auto refused = bench.send(JointTarget{kElbow, 0.6, 1.0, 2});
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("0.6"), std::string::npos) << refused.error().message;
  EXPECT_FALSE(bench.send(JointTarget{kElbow, 0.2, 3.0, 3}));
  bench.run_ms(1000);
  EXPECT_EQ(bench.drives.joint_position(kElbow), 0.3);
  bool saw_limit_fault = false, saw_velocity_fault = false;
  for (const DriveFault& f : bench.faults()) {
    if (f.code == FaultCode::over_position_limit && f.node == kElbow && f.active) {
      saw_limit_fault = true;
      EXPECT_EQ(f.detail, kJointTargetBase + kElbow);
    }
    if (f.code == FaultCode::over_velocity_limit && f.node == kElbow) saw_velocity_fault = true;
  }
  EXPECT_TRUE(saw_limit_fault);
  EXPECT_TRUE(saw_velocity_fault);
}

TEST(DriveEmulator, MalformedCommandsAreCountedAndAnsweredWithABadCommandFault) {
  Bench bench;
  bench.run_ms(1);
  CanFrame truncated = *encode(JointTarget{kElbow, 0.3, 1.0, 1});
  truncated.len = 5;
  auto result = bench.drives.handle(truncated, bench.now_ns);
  ASSERT_FALSE(result);
  EXPECT_NE(result.error().message.find("truncated"), std::string::npos);
  CanFrame unknown;
  unknown.id = 0x7AB;
  EXPECT_FALSE(bench.drives.handle(unknown, bench.now_ns));
  EXPECT_EQ(bench.drives.bad_frames(), 2u);
  bench.run_ms(1);
  const auto faults = bench.faults();
  ASSERT_EQ(faults.size(), 2u);
  EXPECT_EQ(faults[0], (DriveFault{kElbow, FaultCode::bad_command, true,
                                   static_cast<uint16_t>(kJointTargetBase + kElbow)}));
  EXPECT_FALSE(faults[1].active);
  EXPECT_EQ(bench.drives.joint_position(kElbow), 0.0);
}

TEST(DriveEmulator, GripperCommandsReachTheWorldAndTheWorldSetsTheReport) {
  Bench bench;
  bench.run_ms(1);
  ASSERT_TRUE(bench.send(GripperCommand{kRightGripperNode, GripperAction::close, 40, 5}));
  const auto command = bench.drives.gripper_command(Side::right);
  ASSERT_TRUE(command);
  EXPECT_EQ(command->action, GripperAction::close);
  EXPECT_EQ(command->force_n, 40);
  EXPECT_FALSE(bench.drives.gripper_command(Side::left));
  bench.drives.set_gripper_state(Side::right, 0.012, 38.5, true);
  bench.run_ms(20);
  std::optional<GripperState> report;
  for (const Message& m : bench.sent)
    if (auto* g = std::get_if<GripperState>(&m); g && g->node == kRightGripperNode) report = *g;
  ASSERT_TRUE(report);
  EXPECT_EQ(report->opening_m, 0.012);
  EXPECT_EQ(report->force_n, 38.5);
  EXPECT_TRUE(report->holding());
  EXPECT_TRUE(report->status & kGripperClosing);
}

}  // namespace
}  // namespace unfurl::hw
