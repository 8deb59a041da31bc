// One suite over both transports: the loopback bus (always) and SocketCAN (where the kernel has
// AF_CAN and a virtual interface is up; otherwise every test skips with the reason printed).
#include <gtest/gtest.h>
#include <linux/can/error.h>
#include <sys/socket.h>

#include <atomic>
#include <cstdlib>
#include <thread>

#include "unfurl/hw/can_arm.hpp"
#include "unfurl/hw/can_bus.hpp"
#include "unfurl/hw/drive_emulator.hpp"
#include "unfurl/hw/loopback_transport.hpp"
#include "unfurl/hw/socketcan_transport.hpp"

namespace unfurl::hw {
namespace {

using TransportPair = std::pair<std::unique_ptr<CanTransport>, std::unique_ptr<CanTransport>>;

struct LoopbackBus {
  static constexpr bool kSupportsErrorInjection = true;
  static Result<TransportPair> open() {
    auto pair = LoopbackTransport::pair();
    if (!pair) return pair.error();
    return TransportPair{std::move(pair->first), std::move(pair->second)};
  }
};

// Two raw sockets on one (virtual) interface see each other's frames. The interface is
// $UNFURL_CAN_INTERFACE, default vcan0 (`ip link add vcan0 type vcan && ip link set vcan0 up`).
struct SocketCanBus {
  static constexpr bool kSupportsErrorInjection = false;
  static std::string interface() {
    const char* name = std::getenv("UNFURL_CAN_INTERFACE");
    return name ? name : "vcan0";
  }
  static Result<TransportPair> open() {
    if (Status ok = socketcan_available(); !ok) return ok.error();
    auto a = SocketCanTransport::open(interface());
    if (!a) return a.error();
    auto b = SocketCanTransport::open(interface());
    if (!b) return b.error();
    return TransportPair{std::move(*a), std::move(*b)};
  }
};

template <class Bus>
class CanTransportSuite : public ::testing::Test {
 protected:
  void SetUp() override {
    auto pair = Bus::open();
    if (!pair) GTEST_SKIP() << "SocketCAN unavailable, skipping: " << pair.error().message;
    a_ = std::move(pair->first);
    b_ = std::move(pair->second);
  }
  std::optional<CanFrame> next_frame(CanTransport& transport, int timeout_ms = 500) {
    auto frame = transport.receive(timeout_ms);
    EXPECT_TRUE(frame) << frame.error().message;
    return frame ? *frame : std::nullopt;
  }
  std::unique_ptr<CanTransport> a_, b_;
};

using Buses = ::testing::Types<LoopbackBus, SocketCanBus>;
class BusNames {
 public:
  template <class T>
  static std::string GetName(int) {
    return std::is_same_v<T, LoopbackBus> ? "Loopback" : "SocketCan";
  }
};
TYPED_TEST_SUITE(CanTransportSuite, Buses, BusNames);

TYPED_TEST(CanTransportSuite, EveryProtocolMessageCrossesTheBusUnchanged) {
  const std::vector<Message> messages = {
      JointTarget{3, 0.25, 1.5, 9},
      JointState{12, -0.5, 0.125, 2.5, kJointEnabled},
      GripperCommand{17, GripperAction::close, 30, 2},
      GripperState{18, 0.05, 10, kGripperHolding},
      Heartbeat{123456},
      EStop{EStopSource::watchdog},
      EStopReset{},
      DriveFault{9, FaultCode::encoder, true, 77},
  };
  for (const Message& message : messages) ASSERT_TRUE(this->a_->send(*encode(message)));
  for (const Message& message : messages) {
    auto frame = this->next_frame(*this->b_);
    ASSERT_TRUE(frame) << "lost " << describe(message);
    auto back = decode(*frame);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(*back, message) << describe(*back);
  }
}

TYPED_TEST(CanTransportSuite, ExtendedAndRemoteFramesKeepTheirKind) {
  CanFrame extended;
  extended.extended = true;
  extended.id = 0x1ABCDEF0;
  extended.len = 3;
  extended.data[0] = 1, extended.data[1] = 2, extended.data[2] = 3;
  CanFrame remote;
  remote.id = 0x123;
  remote.remote = true;
  remote.len = 4;
  ASSERT_TRUE(this->a_->send(extended));
  ASSERT_TRUE(this->a_->send(remote));
  EXPECT_EQ(this->next_frame(*this->b_), extended);
  EXPECT_EQ(this->next_frame(*this->b_), remote);
}

TYPED_TEST(CanTransportSuite, FdFramesCarry64Bytes) {
  if (auto* socketcan = dynamic_cast<SocketCanTransport*>(this->a_.get());
      socketcan && !socketcan->fd_enabled())
    GTEST_SKIP() << "interface " << SocketCanBus::interface() << " has no CAN FD MTU";
  CanFrame fd;
  fd.fd = true;
  fd.fd_flags = CANFD_BRS;
  fd.id = 0x456;
  fd.len = 64;
  for (int i = 0; i < 64; ++i) fd.data[i] = static_cast<uint8_t>(i * 3);
  ASSERT_TRUE(this->a_->send(fd));
  EXPECT_EQ(this->next_frame(*this->b_), fd);
}

TYPED_TEST(CanTransportSuite, ReceiveTimesOutWithNothing) {
  auto frame = this->b_->receive(20);
  ASSERT_TRUE(frame) << frame.error().message;
  EXPECT_FALSE(*frame);
}

TYPED_TEST(CanTransportSuite, FiltersPassOnlyMatchingFrames) {
  const CanFilter filters[] = {
      exact_standard_id(kHeartbeatId),
      {kJointStateBase, 0x7C0 | CAN_EFF_FLAG | CAN_RTR_FLAG},  // 0x180..0x1BF
  };
  ASSERT_TRUE(this->b_->set_filters(filters));
  CanFrame frame;
  frame.len = 1;
  for (uint32_t id : {0x010u, 0x011u, 0x180u, 0x1BFu, 0x1C0u, 0x000u}) {
    frame.id = id;
    ASSERT_TRUE(this->a_->send(frame));
  }
  CanFrame extended = frame;
  extended.extended = true;
  extended.id = 0x010;  // same low bits, but extended: not an exact standard-id match
  ASSERT_TRUE(this->a_->send(extended));
  std::vector<uint32_t> got;
  while (auto f = this->next_frame(*this->b_, 100)) got.push_back(f->id);
  EXPECT_EQ(got, (std::vector<uint32_t>{0x010, 0x180, 0x1BF}));

  // Inverted: everything but 0x010; no filters: nothing.
  const CanFilter inverted[] = {{kHeartbeatId | CAN_INV_FILTER, CAN_SFF_MASK}};
  ASSERT_TRUE(this->b_->set_filters(inverted));
  for (uint32_t id : {0x010u, 0x011u}) {
    frame.id = id;
    ASSERT_TRUE(this->a_->send(frame));
  }
  auto only = this->next_frame(*this->b_, 100);
  ASSERT_TRUE(only);
  EXPECT_EQ(only->id, 0x011u);
  EXPECT_FALSE(this->next_frame(*this->b_, 50));
  ASSERT_TRUE(this->b_->set_filters({}));
  ASSERT_TRUE(this->a_->send(frame));
  EXPECT_FALSE(this->next_frame(*this->b_, 50));
}

// The protocol end to end on this transport: the drives (emulator thread on one end) follow an
// arm's targets sent through a CanBus on the other end.
TYPED_TEST(CanTransportSuite, ArmReachesItsTargetThroughTheEmulatedDrives) {
  std::atomic<bool> running{true};
  DriveEmulator drives;
  std::thread drive_thread([&] {
    Status served = serve_drive_emulator(
        drives, *this->b_, steady_now_ns, [&] { return running.load(); }, 1);
    EXPECT_TRUE(served) << served.error().message;
  });
  struct JoinOnExit {  // also on an early ASSERT return
    std::atomic<bool>& running;
    std::thread& thread;
    ~JoinOnExit() {
      running = false;
      if (thread.joinable()) thread.join();
    }
  } join_on_exit{running, drive_thread};
  {
    CanBus bus(std::move(this->a_));
    ASSERT_TRUE(bus.start());
    std::vector<JointLimits> limits(kArmJointCount, JointLimits{-2, 2, 4, 30});
    CanArm arm(bus, "left arm", CanArm::arm_nodes(Side::left), limits);
    ASSERT_TRUE(arm.configure());
    ASSERT_TRUE(arm.activate());
    const std::vector<double> target = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7};
    const std::vector<double> speed(kArmJointCount, 4.0);
    // The drives take targets once they have seen a heartbeat (their reports say enabled).
    const int64_t deadline = steady_now_ns() + 3'000'000'000;
    auto enabled = [&] {
      auto state = arm.joint_states();
      return state && (state->joints[0].status & kJointEnabled);
    };
    while (!enabled() && steady_now_ns() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    ASSERT_TRUE(enabled()) << "drives not enabled within 3 s";
    ASSERT_TRUE(arm.set_joint_targets(target, speed));
    bool reached = false;
    while (!reached && steady_now_ns() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      auto state = arm.joint_states();
      ASSERT_TRUE(state) << state.error().message;
      reached = true;
      for (int j = 0; j < kArmJointCount; ++j)
        reached &= std::abs(state->joints[j].position_rad - target[j]) < 1e-6;
    }
    EXPECT_TRUE(reached) << "arm did not reach its target within 3 s";
    EXPECT_TRUE(arm.health()) << arm.health().error().message;
    EXPECT_GT(bus.heartbeats_sent(), 0u);
    // Drives first: closing the bus under them would end their loop with "peer closed".
    running = false;
    drive_thread.join();
    bus.stop();
  }
}

// Loopback-only: error frames can be injected by the peer (a SocketCAN peer cannot send them).
TEST(LoopbackTransport, SelectedErrorFramesComeBackAsErrorsNamingTheCondition) {
  auto pair = LoopbackTransport::pair();
  ASSERT_TRUE(pair);
  auto& [a, b] = *pair;
  CanFrame bus_off;
  bus_off.error = true;
  bus_off.id = CAN_ERR_BUSOFF;
  bus_off.len = CAN_ERR_DLC;
  ASSERT_TRUE(a->send(bus_off));
  auto got = b->receive(500);
  ASSERT_FALSE(got);
  EXPECT_NE(got.error().message.find("bus off"), std::string::npos) << got.error().message;

  CanFrame tx_timeout = bus_off;
  tx_timeout.id = CAN_ERR_TX_TIMEOUT;
  ASSERT_TRUE(a->send(tx_timeout));
  got = b->receive(500);
  ASSERT_FALSE(got);
  EXPECT_NE(got.error().message.find("tx timeout"), std::string::npos);

  // Not in the error mask: dropped like a filtered frame.
  CanFrame warning = bus_off;
  warning.id = CAN_ERR_CRTL;
  ASSERT_TRUE(a->send(warning));
  got = b->receive(50);
  ASSERT_TRUE(got);
  EXPECT_FALSE(*got);
  EXPECT_EQ(b->filtered_count(), 1u);
  ASSERT_TRUE(b->set_error_mask(CAN_ERR_CRTL));
  warning.data[1] = CAN_ERR_CRTL_RX_OVERFLOW;
  ASSERT_TRUE(a->send(warning));
  got = b->receive(500);
  ASSERT_FALSE(got);
  EXPECT_NE(got.error().message.find("rx overflow"), std::string::npos) << got.error().message;
}

TEST(LoopbackTransport, APeerClosingIsAnErrorOnBothCalls) {
  auto pair = LoopbackTransport::pair();
  ASSERT_TRUE(pair);
  pair->second.reset();
  auto got = pair->first->receive(500);
  ASSERT_FALSE(got);
  EXPECT_NE(got.error().message.find("peer closed"), std::string::npos) << got.error().message;
  Status sent = pair->first->send(*encode(Heartbeat{1}));
  ASSERT_FALSE(sent);
  EXPECT_NE(sent.error().message.find("peer closed"), std::string::npos) << sent.error().message;
}

TEST(LoopbackTransport, ForeignDatagramsAreErrorsNotFrames) {
  auto fds = unix_socket_pair(SOCK_SEQPACKET);
  ASSERT_TRUE(fds);
  LoopbackTransport transport(std::move(fds->second), "test");
  const char junk[5] = {1, 2, 3, 4, 5};
  ASSERT_EQ(::send(fds->first.get(), junk, sizeof junk, 0), 5);
  auto got = transport.receive(500);
  ASSERT_FALSE(got);
  EXPECT_NE(got.error().message.find("5 bytes"), std::string::npos) << got.error().message;
  unsigned char bad_len[CAN_MTU] = {0x23, 0x01, 0, 0, 12};  // len 12 in a classic frame
  ASSERT_EQ(::send(fds->first.get(), bad_len, sizeof bad_len, 0), static_cast<ssize_t>(CAN_MTU));
  got = transport.receive(500);
  ASSERT_FALSE(got);
  EXPECT_NE(got.error().message.find("len 12"), std::string::npos) << got.error().message;
}

TEST(LoopbackTransport, ListenAcceptAndConnectByPath) {
  char dir_pattern[] = "/tmp/unfurl-can-XXXXXX";
  ASSERT_TRUE(mkdtemp(dir_pattern));
  const std::string path = std::string(dir_pattern) + "/can.sock";
  {
    auto server = LoopbackServer::listen(path);
    ASSERT_TRUE(server) << server.error().message;
    auto none = server->accept(10);
    ASSERT_FALSE(none);
    EXPECT_NE(none.error().message.find("timed out"), std::string::npos);
    auto client = LoopbackTransport::connect(path);
    ASSERT_TRUE(client) << client.error().message;
    auto accepted = server->accept(500);
    ASSERT_TRUE(accepted) << accepted.error().message;
    ASSERT_TRUE((*client)->send(*encode(Heartbeat{5})));
    auto frame = (*accepted)->receive(500);
    ASSERT_TRUE(frame && *frame);
    EXPECT_EQ(std::get<Heartbeat>(*decode(**frame)).counter, 5u);
  }
  auto refused = LoopbackTransport::connect(path);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find(path), std::string::npos);
  rmdir(dir_pattern);
}

TEST(SocketCanTransport, OpeningWithoutAfCanIsAClearError) {
  if (socketcan_available()) GTEST_SKIP() << "this kernel has AF_CAN; nothing to refuse";
  auto transport = SocketCanTransport::open("can0");
  ASSERT_FALSE(transport);
  EXPECT_NE(transport.error().message.find("socketcan can0"), std::string::npos);
  EXPECT_NE(transport.error().message.find("EAFNOSUPPORT"), std::string::npos)
      << transport.error().message;
  auto bad_name = SocketCanTransport::open("an-interface-name-that-is-too-long");
  ASSERT_FALSE(bad_name);
  EXPECT_NE(bad_name.error().message.find("interface name"), std::string::npos);
}

}  // namespace
}  // namespace unfurl::hw
