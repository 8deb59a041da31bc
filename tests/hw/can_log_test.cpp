#include "unfurl/hw/can_log.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "unfurl/hw/can_protocol.hpp"

namespace unfurl::hw {
namespace {

std::string source_dir() {
  const char* dir = std::getenv("UNFURL_SOURCE_DIR");
  return dir ? dir : ".";
}

TEST(CanLog, FormatsAsCandumpDoes) {
  LoggedFrame entry;
  entry.timestamp_us = 1436509052'249713;
  entry.frame.id = 0x123;
  entry.frame.len = 4;
  entry.frame.data = {0xDE, 0xAD, 0xBE, 0xEF};
  EXPECT_EQ(format_log_line(entry), "(1436509052.249713) can0 123#DEADBEEF");
  entry.frame.extended = true;
  entry.frame.id = 0x1234567;
  EXPECT_EQ(format_frame(entry.frame), "01234567#DEADBEEF");
  entry.frame.extended = false;
  entry.frame.fd = true;
  entry.frame.fd_flags = CANFD_BRS;
  entry.frame.id = 0x123;
  EXPECT_EQ(format_frame(entry.frame), "123##1DEADBEEF");
  CanFrame remote;
  remote.id = 0x7FF;
  remote.remote = true;
  EXPECT_EQ(format_frame(remote), "7FF#R");
  remote.len = 3;
  EXPECT_EQ(format_frame(remote), "7FF#R3");
  CanFrame empty;
  empty.id = 0x10;
  EXPECT_EQ(format_frame(empty), "010#");
}

TEST(CanLog, EveryFrameKindRoundTripsThroughText) {
  std::vector<LoggedFrame> entries;
  auto add = [&](const std::string& token) {
    auto frame = parse_frame(token);
    ASSERT_TRUE(frame) << frame.error().message;
    entries.push_back(
        LoggedFrame{1'000'000 * static_cast<int64_t>(entries.size()) + 17, "vcan0", *frame});
  };
  add("123#DEADBEEF");
  add("000#");
  add("1FFFFFFF#0102030405060708");
  add("456##3" + std::string(128, 'A'));
  add("456##0");
  add("321#R");
  add("321#R8");
  add("20000040#0000000000000000");
  const std::string text = format_log(entries);
  auto back = parse_log(text, "memory");
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(*back, entries);
  EXPECT_TRUE((*back)[3].frame.fd);
  EXPECT_EQ((*back)[3].frame.len, 64);
  EXPECT_TRUE((*back)[5].frame.remote);
  EXPECT_EQ((*back)[6].frame.len, 8);
  EXPECT_TRUE((*back)[7].frame.error);
  EXPECT_EQ((*back)[7].frame.id, 0x40u);  // CAN_ERR_BUSOFF

  char dir[] = "/tmp/unfurl-canlog-XXXXXX";
  ASSERT_TRUE(mkdtemp(dir));
  const std::string path = std::string(dir) + "/trace.log";
  ASSERT_TRUE(write_can_log(path, entries));
  auto read = read_can_log(path);
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(*read, entries);
  std::filesystem::remove_all(dir);
}

TEST(CanLog, AcceptsDotSeparatedBytesAndTheLen8DlcSuffix) {
  auto dotted = parse_frame("123#DE.AD.BE.EF");
  ASSERT_TRUE(dotted) << dotted.error().message;
  EXPECT_EQ(dotted->len, 4);
  EXPECT_EQ(dotted->data[3], 0xEF);
  auto dlc = parse_frame("123#0102030405060708_F");
  ASSERT_TRUE(dlc) << dlc.error().message;
  EXPECT_EQ(dlc->len, 8);
}

TEST(CanLog, ParseErrorsNameTheLineAndTheToken) {
  const std::string text =
      "(1.000000) can0 123#00\n"
      "\n"
      "(2.000000) can0 12G#00\n";
  auto result = parse_log(text, "trace.log");
  ASSERT_FALSE(result);
  EXPECT_EQ(result.error().message, "trace.log:3: token '12G#00': id '12G' is not hexadecimal");

  struct Case {
    std::string line, expected;
  };
  const std::vector<Case> cases = {
      {"(1.000000) can0 123#0", "odd number of hex digits"},
      {"(1.000000) can0 123#0G", "data byte '0G' is not hexadecimal"},
      {"(1.000000) can0 1234#00", "must have 3 (standard) or 8 (extended) hex digits"},
      {"(1.000000) can0 800#00", "exceeds 11 bits"},
      {"(1.000000) can0 123#000000000000000000", "more than 8 data bytes"},
      {"(1.000000) can0 123##400", "FD flags '4'"},
      {"(1.000000) can0 123##1" + std::string(18, '0'), "not a CAN FD length"},
      {"(1.000000) can0 123#R9", "not 0..8"},
      {"(1.000000) can0 123DEAD", "no '#'"},
      {"1.000000 can0 123#00", "timestamp must be"},
      {"(1.0) can0 123#00", "exactly 6 digits"},
      {"(1.00000x) can0 123#00", "not decimal"},
      {"(1.000000) can0", "got 2 tokens"},
      {"(1.000000) can0 123#00 extra", "got 4 tokens"},
  };
  for (const Case& c : cases) {
    auto entry = parse_log_line(c.line, "t.log", 7);
    ASSERT_FALSE(entry) << c.line;
    EXPECT_NE(entry.error().message.find(c.expected), std::string::npos)
        << c.line << " -> " << entry.error().message;
    EXPECT_EQ(entry.error().message.rfind("t.log:7: ", 0), 0u) << entry.error().message;
  }
}

// The fixture is a recorded exchange with one drive; replaying it through the decoder must give
// the story it tells: rising heartbeats, the joint reaching its target at no more than the
// commanded velocity, and a heartbeat-lost fault over 100 ms after the last heartbeat.
TEST(CanLog, FixtureTraceReplaysThroughTheDecoder) {
  auto trace = read_can_log(source_dir() + "/tests/hw/data/drive-trace.log");
  ASSERT_TRUE(trace) << trace.error().message;
  ASSERT_GT(trace->size(), 40u);
  std::optional<uint32_t> last_counter;
  int64_t last_heartbeat_us = 0;
  std::optional<JointTarget> target;
  std::optional<JointState> previous;
  int64_t previous_us = 0;
  std::optional<int64_t> fault_us;
  std::vector<std::string> undecodable;
  for (const LoggedFrame& entry : *trace) {
    auto message = decode(entry.frame);
    if (!message) {
      undecodable.push_back(message.error().message);
      continue;
    }
    if (auto* heartbeat = std::get_if<Heartbeat>(&*message)) {
      if (last_counter) {
        EXPECT_EQ(heartbeat->counter, *last_counter + 1);
      }
      last_counter = heartbeat->counter;
      last_heartbeat_us = entry.timestamp_us;
    } else if (auto* t = std::get_if<JointTarget>(&*message)) {
      target = *t;
    } else if (auto* state = std::get_if<JointState>(&*message)) {
      ASSERT_EQ(state->node, 4);
      if (previous && target) {
        const double dt_s = (entry.timestamp_us - previous_us) * 1e-6;
        EXPECT_LE(std::abs(state->position_rad - previous->position_rad),
                  target->velocity_limit_rad_s * dt_s + 1e-6);
      }
      previous = *state;
      previous_us = entry.timestamp_us;
    } else if (auto* fault = std::get_if<DriveFault>(&*message)) {
      EXPECT_EQ(fault->code, FaultCode::heartbeat_lost);
      EXPECT_TRUE(fault->active);
      fault_us = entry.timestamp_us;
    }
  }
  ASSERT_TRUE(target);
  EXPECT_EQ(target->position_rad, 0.1);
  ASSERT_TRUE(previous);
  EXPECT_EQ(previous->position_rad, 0.1);
  EXPECT_TRUE(previous->status & kJointFaulted);
  ASSERT_TRUE(fault_us);
  EXPECT_GT(*fault_us - last_heartbeat_us, 100'000);
  ASSERT_EQ(undecodable.size(), 1u);
  EXPECT_NE(undecodable[0].find("0x7FF"), std::string::npos) << undecodable[0];
  EXPECT_NE(undecodable[0].find("remote"), std::string::npos) << undecodable[0];
}

}  // namespace
}  // namespace unfurl::hw
