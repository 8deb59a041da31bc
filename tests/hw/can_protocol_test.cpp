#include "unfurl/hw/can_protocol.hpp"

#include <gtest/gtest.h>

#include <random>

#include "unfurl/hw/can_log.hpp"

namespace unfurl::hw {
namespace {

CanFrame frame_of(const std::string& text) {
  auto frame = parse_frame(text);
  EXPECT_TRUE(frame) << frame.error().message;
  return frame ? *frame : CanFrame{};
}

std::string error_of(const CanFrame& frame) {
  auto message = decode(frame);
  EXPECT_FALSE(message) << "decoded " << describe(*message);
  return message ? "" : message.error().message;
}

// One of every message kind, with values that are whole quanta (they round-trip exactly).
std::vector<Message> one_of_each() {
  return {
      JointTarget{arm_joint_node(Side::left, 3), -1.234567, 0.75, 42},
      JointTarget{kHeadTiltNode, 0.5, 65.535, 255},
      JointState{arm_joint_node(Side::right, 6), 12.345678, -3.5, -7.5,
                 kJointEnabled | kJointAtTarget},
      JointState{kHeadPanNode, -0.000001, 32.767, 40.94, kJointFaulted | kJointEStopLatched},
      GripperCommand{kLeftGripperNode, GripperAction::close, 35.5, 7},
      GripperCommand{kRightGripperNode, GripperAction::open, 0, 0},
      GripperState{kRightGripperNode, 0.08512, 12.3, kGripperHolding | kGripperClosing},
      Heartbeat{0xDEADBEEF},
      EStop{EStopSource::operator_button},
      EStopReset{},
      DriveFault{arm_joint_node(Side::left, 0), FaultCode::heartbeat_lost, true, 0},
      DriveFault{kLeftGripperNode, FaultCode::over_position_limit, false, 0x104},
  };
}

TEST(CanProtocol, EveryMessageKindRoundTripsExactly) {
  for (const Message& message : one_of_each()) {
    auto frame = encode(message);
    ASSERT_TRUE(frame) << describe(message) << ": " << frame.error().message;
    EXPECT_TRUE(validate(*frame));
    auto back = decode(*frame);
    ASSERT_TRUE(back) << format_frame(*frame) << ": " << back.error().message;
    EXPECT_EQ(*back, message) << describe(message) << " came back as " << describe(*back);
  }
}

TEST(CanProtocol, RandomValuesRoundTripWithinOneQuantum) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> position(-kMaxJointPositionRad, kMaxJointPositionRad);
  std::uniform_real_distribution<double> velocity(-kMaxJointVelocityRadS, kMaxJointVelocityRadS);
  std::uniform_real_distribution<double> effort(-kMaxJointEffortNm, kMaxJointEffortNm);
  for (int i = 0; i < 1000; ++i) {
    const JointState state{static_cast<uint8_t>(1 + i % 16), position(rng), velocity(rng),
                           effort(rng), static_cast<uint8_t>(i % 16)};
    auto frame = encode(state);
    ASSERT_TRUE(frame) << frame.error().message;
    auto back = decode(*frame);
    ASSERT_TRUE(back) << back.error().message;
    const auto& got = std::get<JointState>(*back);
    EXPECT_EQ(got.node, state.node);
    EXPECT_NEAR(got.position_rad, state.position_rad, 0.5e-6);
    EXPECT_NEAR(got.velocity_rad_s, state.velocity_rad_s, 0.5e-3);
    EXPECT_NEAR(got.effort_nm, state.effort_nm, 0.01);
    EXPECT_EQ(got.status, state.status);
  }
}

// The examples in firmware-config/can-protocol.md, byte for byte.
TEST(CanProtocol, DocumentExamplesDecodeAsDocumented) {
  auto target =
      decode(frame_of("104#40E20100E803"
                      "0700"));
  ASSERT_TRUE(target) << target.error().message;
  EXPECT_EQ(std::get<JointTarget>(*target), (JointTarget{4, 0.123456, 1.0, 7}));

  auto state = decode(frame_of("184#40E20100F4FF1911"));
  ASSERT_TRUE(state) << state.error().message;
  EXPECT_EQ(std::get<JointState>(*state), (JointState{4, 0.123456, -0.012, 5.62, 0x1}));

  auto grip = decode(frame_of("151#01035E01"));
  ASSERT_TRUE(grip) << grip.error().message;
  EXPECT_EQ(std::get<GripperCommand>(*grip),
            (GripperCommand{kLeftGripperNode, GripperAction::close, 35.0, 3}));

  auto grip_state = decode(frame_of("1D1#D0075E010300"));
  ASSERT_TRUE(grip_state) << grip_state.error().message;
  EXPECT_EQ(std::get<GripperState>(*grip_state),
            (GripperState{kLeftGripperNode, 0.02, 35.0, kGripperHolding | kGripperClosing}));

  auto heartbeat = decode(frame_of("010#2A000000"));
  ASSERT_TRUE(heartbeat);
  EXPECT_EQ(std::get<Heartbeat>(*heartbeat).counter, 42u);

  auto estop = decode(frame_of("000#01"));
  ASSERT_TRUE(estop);
  EXPECT_EQ(std::get<EStop>(*estop).source, EStopSource::operator_button);
  EXPECT_TRUE(decode(frame_of("001#A5")));

  auto fault = decode(frame_of("084#01010000"));
  ASSERT_TRUE(fault) << fault.error().message;
  EXPECT_EQ(std::get<DriveFault>(*fault), (DriveFault{4, FaultCode::heartbeat_lost, true, 0}));
}

TEST(CanProtocol, TruncatedAndOverlongFramesNameIdAndLength) {
  for (const Message& message : one_of_each()) {
    CanFrame frame = *encode(message);
    for (int len = 0; len < frame.len; ++len) {
      CanFrame shorter = frame;
      shorter.len = static_cast<uint8_t>(len);
      const std::string error = error_of(shorter);
      EXPECT_NE(error.find("truncated"), std::string::npos) << error;
      EXPECT_NE(error.find(format_frame(frame).substr(0, 3)), std::string::npos) << error;
    }
    if (frame.len < 8) {
      CanFrame longer = frame;
      longer.len = 8;
      EXPECT_NE(error_of(longer).find("too long"), std::string::npos);
    }
  }
}

TEST(CanProtocol, UnknownIdsAndWrongNodeKindsAreRefused) {
  EXPECT_NE(error_of(frame_of("7FF#00")).find("0x7FF"), std::string::npos);
  EXPECT_NE(error_of(frame_of("002#00")).find("unknown id"), std::string::npos);
  // Joint target for a gripper node, gripper command for a joint node, unassigned node 25.
  EXPECT_NE(error_of(frame_of("111#0000000000000000")).find("unknown id"), std::string::npos);
  EXPECT_NE(error_of(frame_of("141#00000000")).find("unknown id"), std::string::npos);
  EXPECT_NE(error_of(frame_of("199#0000000000000000")).find("node 25"), std::string::npos);
  EXPECT_NE(error_of(frame_of("100#0000000000000000")).find("unknown id"), std::string::npos);
  EXPECT_NE(error_of(frame_of("00000104#0000000000000000")).find("standard ids"),
            std::string::npos);
  EXPECT_NE(error_of(frame_of("104##00000000000000000")).find("FD"), std::string::npos);
  EXPECT_NE(error_of(frame_of("104#R")).find("remote"), std::string::npos);
}

TEST(CanProtocol, OutOfRangeAndReservedFieldsNameTheField) {
  // Position 0x7FFFFFFF µrad = 2147 rad > 100 rad.
  const std::string far = error_of(frame_of("104#FFFFFF7F00000000"));
  EXPECT_NE(far.find("position_rad"), std::string::npos) << far;
  EXPECT_NE(far.find("2147"), std::string::npos) << far;
  EXPECT_NE(error_of(frame_of("104#0000000000000001")).find("reserved"), std::string::npos);
  EXPECT_NE(error_of(frame_of("151#02000000")).find("action"), std::string::npos);
  EXPECT_NE(error_of(frame_of("151#0100FFFF")).find("force_n"), std::string::npos);
  EXPECT_NE(error_of(frame_of("1D1#FFFF00000000")).find("opening_m"), std::string::npos);
  EXPECT_NE(error_of(frame_of("1D1#000000001000")).find("status"), std::string::npos);
  EXPECT_NE(error_of(frame_of("000#07")).find("source"), std::string::npos);
  EXPECT_NE(error_of(frame_of("001#00")).find("key"), std::string::npos);
  EXPECT_NE(error_of(frame_of("084#09010000")).find("code"), std::string::npos);
  EXPECT_NE(error_of(frame_of("084#01020000")).find("active"), std::string::npos);
}

TEST(CanProtocol, EncoderRefusesUnrepresentableValues) {
  EXPECT_FALSE(encode(JointTarget{4, std::nan(""), 1, 0}));
  EXPECT_FALSE(encode(JointTarget{4, 101, 1, 0}));
  EXPECT_FALSE(encode(JointTarget{4, 0, -1, 0}));
  EXPECT_FALSE(encode(JointTarget{17, 0, 1, 0}));
  EXPECT_FALSE(encode(GripperCommand{4, GripperAction::close, 10, 0}));
  EXPECT_FALSE(encode(GripperCommand{17, GripperAction::close, 1e9, 0}));
  EXPECT_FALSE(encode(GripperState{17, -0.01, 0, 0}));
  EXPECT_FALSE(encode(DriveFault{0, FaultCode::estop, true, 0}));
  auto error = encode(JointState{4, 0, 0, 50, 0});
  ASSERT_FALSE(error);
  EXPECT_NE(error.error().message.find("effort_nm"), std::string::npos);
}

TEST(CanProtocol, EveryByteStringOfEveryLengthDecodesOrFailsWithoutCrashing) {
  std::mt19937 rng(3);
  int decoded = 0;
  for (uint32_t id = 0; id < 0x200; ++id) {
    for (int trial = 0; trial < 20; ++trial) {
      CanFrame frame;
      frame.id = id;
      frame.len = static_cast<uint8_t>(rng() % 9);
      for (auto& byte : frame.data) byte = static_cast<uint8_t>(rng());
      auto message = decode(frame);
      if (message) {
        ++decoded;
        // Whatever decodes re-encodes to the same frame.
        auto again = encode(*message);
        ASSERT_TRUE(again) << describe(*message);
        EXPECT_EQ(*again, frame) << format_frame(frame) << " vs " << format_frame(*again);
      }
    }
  }
  EXPECT_GT(decoded, 0);
}

TEST(CanProtocol, NodeNamesAndAssignments) {
  EXPECT_EQ(node_name(arm_joint_node(Side::left, 0)), "left arm joint 0");
  EXPECT_EQ(node_name(arm_joint_node(Side::right, 6)), "right arm joint 6");
  EXPECT_EQ(arm_joint_node(Side::right, 6), 14);
  EXPECT_EQ(node_name(kHeadTiltNode), "head tilt");
  EXPECT_EQ(node_name(gripper_node(Side::right)), "right gripper");
  EXPECT_TRUE(is_joint_node(16));
  EXPECT_FALSE(is_joint_node(17));
  EXPECT_TRUE(is_gripper_node(18));
  EXPECT_FALSE(is_gripper_node(19));
  EXPECT_TRUE(is_joint_node(kBaseTravelNode));
  EXPECT_EQ(node_name(kBaseTravelNode), "base travel");
  EXPECT_TRUE(is_joint_node(kBaseLateralNode));
  EXPECT_EQ(node_name(kBaseLateralNode), "base lateral");
  EXPECT_FALSE(is_joint_node(21));
  EXPECT_EQ(node_name(21), "node 21 (unassigned)");
}

}  // namespace
}  // namespace unfurl::hw
