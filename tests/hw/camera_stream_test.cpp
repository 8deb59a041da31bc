#include "unfurl/hw/camera_stream.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <random>
#include <thread>

#include "unfurl/hw/stream_stereo_camera.hpp"

namespace unfurl::hw {
namespace {

RawImage noise_image(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  RawImage image{width, height, std::vector<uint8_t>(size_t(width) * height * 3)};
  for (auto& byte : image.bgr) byte = static_cast<uint8_t>(rng());
  return image;
}

StereoFrame test_frame(uint64_t sequence, int width = 64, int height = 48) {
  return StereoFrame{123'456'789'000 + static_cast<int64_t>(sequence), sequence,
                     noise_image(width, height, static_cast<uint32_t>(2 * sequence)),
                     noise_image(width, height, static_cast<uint32_t>(2 * sequence + 1))};
}

std::pair<UniqueFd, UniqueFd> stream_pair() {
  auto pair = unix_socket_pair(SOCK_STREAM);
  EXPECT_TRUE(pair);
  return std::move(*pair);
}

void write_all(int fd, const std::string& bytes) {
  ASSERT_EQ(::write(fd, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
}

TEST(CameraStream, VgaPairsRoundTripInOrder) {
  auto [a, b] = stream_pair();
  CameraStreamSender sender(std::move(a));
  CameraStreamReceiver receiver(std::move(b));
  // 2 × 640×480×3 ≈ 1.8 MB per pair: far beyond the socket buffer, so send from a thread.
  std::thread writer([&] {
    for (uint64_t s = 1; s <= 3; ++s) {
      Status sent = sender.send(test_frame(s, 640, 480));
      EXPECT_TRUE(sent) << sent.error().message;
    }
  });
  for (uint64_t s = 1; s <= 3; ++s) {
    auto frame = receiver.receive(2000);
    ASSERT_TRUE(frame) << frame.error().message;
    ASSERT_TRUE(*frame);
    EXPECT_EQ(**frame, test_frame(s, 640, 480));
  }
  writer.join();
  auto none = receiver.receive(10);
  ASSERT_TRUE(none);
  EXPECT_FALSE(*none);
}

TEST(CameraStream, SenderRefusesImagesThatDoNotMatchTheirSize) {
  auto [a, b] = stream_pair();
  CameraStreamSender sender(std::move(a));
  StereoFrame frame = test_frame(1);
  frame.right.bgr.pop_back();
  const Status refused = sender.send(frame);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("right image: 9215 bytes, expected 9216"),
            std::string::npos)
      << refused.error().message;
  frame = test_frame(1);
  frame.left.width = 0;
  EXPECT_FALSE(sender.send(frame));
}

struct BadHeader {
  int offset;
  std::string bytes;
  std::string expected;
};

TEST(CameraStream, BadHeadersAreErrorsNamingTheFieldAndStayFailed) {
  const std::vector<BadHeader> cases = {
      {0, "JPEG", "magic"},
      {4, std::string("\x02\x00", 2), "version 2"},
      {6, std::string("\x40\x00", 2), "header size 64"},
      {24, std::string("\x00\x00\x00\x00", 4), "left width 0"},
      {36, std::string("\x00\x40\x00\x00", 4), "right height 16384"},
      {40, std::string("\x01\x00\x00\x00\x00\x00\x00\x00", 8), "payload bytes 1, expected 18432"},
  };
  for (const BadHeader& c : cases) {
    auto [a, b] = stream_pair();
    CameraStreamReceiver receiver(std::move(b));
    std::string header = encode_camera_header(test_frame(1));
    header.replace(c.offset, c.bytes.size(), c.bytes);
    write_all(a.get(), header);
    auto frame = receiver.receive(500);
    ASSERT_FALSE(frame) << c.expected;
    EXPECT_NE(frame.error().message.find("bad header: " + c.expected), std::string::npos)
        << frame.error().message;
    auto again = receiver.receive(0);
    ASSERT_FALSE(again);
    EXPECT_EQ(again.error().message, frame.error().message);
  }
}

TEST(CameraStream, ASenderClosingMidFrameIsATruncatedFrame) {
  auto [a, b] = stream_pair();
  CameraStreamReceiver receiver(std::move(b));
  write_all(a.get(), encode_camera_header(test_frame(1)) + std::string(100, 'x'));
  a.reset();
  auto frame = receiver.receive(500);
  ASSERT_FALSE(frame);
  EXPECT_NE(frame.error().message.find("inside a left image (100 of 9216 bytes)"),
            std::string::npos)
      << frame.error().message;
}

TEST(CameraStream, ASenderStallingMidFrameTimesOut) {
  auto [a, b] = stream_pair();
  CameraStreamReceiver receiver(std::move(b));
  write_all(a.get(), encode_camera_header(test_frame(1)).substr(0, 20));
  auto frame = receiver.receive(500, 30);
  ASSERT_FALSE(frame);
  EXPECT_NE(frame.error().message.find("truncated header: 20 of 48 bytes"), std::string::npos)
      << frame.error().message;
}

TEST(CameraStream, ListenAndConnectByPath) {
  char dir[] = "/tmp/unfurl-camera-XXXXXX";
  ASSERT_TRUE(mkdtemp(dir));
  const std::string path = std::string(dir) + "/camera.sock";
  auto server = CameraStreamServer::listen(path);
  ASSERT_TRUE(server) << server.error().message;
  auto sender = CameraStreamSender::connect(path);
  ASSERT_TRUE(sender) << sender.error().message;
  auto accepted = server->accept(500);
  ASSERT_TRUE(accepted) << accepted.error().message;
  CameraStreamReceiver receiver(std::move(*accepted));
  ASSERT_TRUE(sender->send(test_frame(9)));
  auto frame = receiver.receive(500);
  ASSERT_TRUE(frame && *frame);
  EXPECT_EQ((*frame)->sequence, 9u);
  std::filesystem::remove_all(dir);
}

TEST(StreamStereoCamera, KeepsTheNewestPairAndReportsAClosedStream) {
  auto [a, b] = stream_pair();
  CameraStreamSender sender(std::move(a));
  StreamStereoCamera camera("head camera", CameraStreamReceiver(std::move(b)), 1000);
  EXPECT_FALSE(camera.latest_frame());
  EXPECT_FALSE(camera.activate());
  ASSERT_TRUE(camera.configure());
  ASSERT_TRUE(camera.activate());
  auto none = camera.latest_frame();
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no frame yet"), std::string::npos);
  for (uint64_t s = 1; s <= 3; ++s) ASSERT_TRUE(sender.send(test_frame(s)));
  for (int i = 0; i < 500 && camera.frames_received() < 3; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  auto latest = camera.latest_frame();
  ASSERT_TRUE(latest) << latest.error().message;
  EXPECT_EQ(*latest, test_frame(3));
  EXPECT_TRUE(camera.health());

  sender = CameraStreamSender(UniqueFd());  // closes the sending end
  for (int i = 0; i < 500 && camera.health(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  const Status health = camera.health();
  ASSERT_FALSE(health);
  EXPECT_NE(health.error().message.find("sender closed the stream"), std::string::npos)
      << health.error().message;
  ASSERT_TRUE(camera.deactivate());
}

}  // namespace
}  // namespace unfurl::hw
