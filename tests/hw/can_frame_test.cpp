#include "unfurl/hw/can_frame.hpp"

#include <gtest/gtest.h>
#include <linux/can/error.h>

#include <cstring>

#include "unfurl/hw/can_filter.hpp"

namespace unfurl::hw {
namespace {

TEST(CanFrame, ClassicFramesMatchTheKernelStructLayout) {
  CanFrame frame;
  frame.id = 0x123;
  frame.len = 3;
  frame.data[0] = 0xAA, frame.data[1] = 0xBB, frame.data[2] = 0xCC;
  auto wire = to_can_frame(frame);
  ASSERT_TRUE(wire);
  EXPECT_EQ(wire->can_id, 0x123u);
  EXPECT_EQ(wire->len, 3);
  EXPECT_EQ(wire->data[2], 0xCC);
  unsigned char bytes[CAN_MTU];
  std::memcpy(bytes, &*wire, CAN_MTU);
  EXPECT_EQ(bytes[0], 0x23);  // can_id little-endian at offset 0
  EXPECT_EQ(bytes[4], 3);     // len at offset 4
  EXPECT_EQ(bytes[8], 0xAA);  // data at offset 8
  auto back = frame_from_wire_bytes(bytes, CAN_MTU);
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, frame);

  frame.extended = true;
  frame.id = 0x1ABCDEF;
  EXPECT_EQ(to_can_frame(frame)->can_id, 0x1ABCDEFu | CAN_EFF_FLAG);
  EXPECT_EQ(*from_can_frame(*to_can_frame(frame)), frame);
}

TEST(CanFrame, FdFramesCarryTheFdfFlagAndOnlyFdLengths) {
  CanFrame frame;
  frame.fd = true;
  frame.fd_flags = CANFD_BRS;
  frame.id = 0x7FF;
  frame.len = 48;
  frame.data[47] = 0x5A;
  auto wire = to_canfd_frame(frame);
  ASSERT_TRUE(wire);
  EXPECT_EQ(wire->flags, CANFD_BRS | CANFD_FDF);
  auto back = from_canfd_frame(*wire);
  ASSERT_TRUE(back);
  EXPECT_EQ(*back, frame);
  frame.len = 13;
  ASSERT_FALSE(validate(frame));
  EXPECT_NE(validate(frame).error().message.find("len 13"), std::string::npos);
  EXPECT_FALSE(to_canfd_frame(frame));
  EXPECT_FALSE(to_can_frame(CanFrame{.fd = true}));
}

TEST(CanFrame, InvalidFramesAreRefusedWithTheReason) {
  CanFrame frame;
  frame.id = 0x800;
  EXPECT_NE(validate(frame).error().message.find("does not fit 11 bits"), std::string::npos);
  frame.id = 0x100;
  frame.len = 9;
  EXPECT_NE(validate(frame).error().message.find("len 9 > 8"), std::string::npos);
  struct can_frame wire {};
  wire.len = 9;
  EXPECT_FALSE(from_can_frame(wire));
  EXPECT_NE(frame_from_wire_bytes(&wire, 10).error().message.find("10 bytes"), std::string::npos);
  CanFrame remote_fd;
  remote_fd.fd = true;
  remote_fd.remote = true;
  EXPECT_FALSE(validate(remote_fd));
}

TEST(CanFrame, EqualityIgnoresBytesBeyondTheLength) {
  CanFrame a, b;
  a.len = b.len = 2;
  a.data[5] = 1;
  EXPECT_EQ(a, b);
  b.data[1] = 1;
  EXPECT_NE(a, b);
}

// Cases from the kernel's can_rcv_filter (net/can/af_can.c).
TEST(CanFilter, MatchesLikeTheKernel) {
  const uint32_t sff = 0x123, eff = 0x123 | CAN_EFF_FLAG, rtr = 0x123 | CAN_RTR_FLAG;
  EXPECT_TRUE(filter_matches({0, 0}, sff));  // mask 0: everything
  EXPECT_TRUE(filter_matches({0, 0}, eff));
  EXPECT_TRUE(filter_matches({0x123, CAN_SFF_MASK}, sff));
  EXPECT_TRUE(filter_matches({0x123, CAN_SFF_MASK}, eff)) << "mask without EFF ignores the kind";
  EXPECT_TRUE(filter_matches({0x123, CAN_SFF_MASK}, rtr));
  EXPECT_FALSE(filter_matches({0x123, CAN_SFF_MASK | CAN_EFF_FLAG}, eff));
  EXPECT_FALSE(filter_matches({0x123, CAN_SFF_MASK | CAN_RTR_FLAG}, rtr));
  EXPECT_TRUE(filter_matches({0x123 | CAN_EFF_FLAG, CAN_EFF_MASK | CAN_EFF_FLAG}, eff));
  EXPECT_FALSE(filter_matches({0x123 | CAN_EFF_FLAG, CAN_EFF_MASK | CAN_EFF_FLAG}, sff));
  EXPECT_FALSE(filter_matches({0x123 | CAN_INV_FILTER, CAN_SFF_MASK}, sff));
  EXPECT_TRUE(filter_matches({0x124 | CAN_INV_FILTER, CAN_SFF_MASK}, sff));
  // An SFF filter with EFF in the mask compares only the 11 id bits of the frame.
  EXPECT_TRUE(filter_matches({0x123, CAN_EFF_MASK | CAN_EFF_FLAG}, 0x123));
}

TEST(CanFilter, ErrorFramesPassOnlyByTheErrorMask) {
  CanFrame bus_off;
  bus_off.error = true;
  bus_off.id = CAN_ERR_BUSOFF;
  const CanFilter everything[] = {{0, 0}};
  EXPECT_FALSE(passes(everything, 0, bus_off));
  EXPECT_TRUE(passes({}, CAN_ERR_BUSOFF, bus_off));
  EXPECT_FALSE(passes({}, CAN_ERR_TX_TIMEOUT, bus_off));
  CanFrame data;
  EXPECT_FALSE(passes({}, ~0u, data)) << "no filters: no data frames";
  EXPECT_TRUE(passes(everything, 0, data));
}

}  // namespace
}  // namespace unfurl::hw
