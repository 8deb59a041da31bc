#include "unfurl/hw/camera_stream.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "unfurl/core/strings.hpp"

namespace unfurl::hw {
namespace {

void put(std::string& out, uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
}

uint64_t get(const uint8_t* in, int bytes) {
  uint64_t value = 0;
  for (int i = 0; i < bytes; ++i) value |= static_cast<uint64_t>(in[i]) << (8 * i);
  return value;
}

Status check_image(const char* which, const RawImage& image) {
  if (image.width < 1 || image.width > kCameraStreamMaxSide || image.height < 1 ||
      image.height > kCameraStreamMaxSide)
    return Error{cat("camera stream: ", which, " image: ", image.width, "x", image.height,
                     " outside 1..", kCameraStreamMaxSide)};
  const size_t expected = size_t(image.width) * size_t(image.height) * 3;
  if (image.bgr.size() != expected)
    return Error{cat("camera stream: ", which, " image: ", image.bgr.size(), " bytes, expected ",
                     expected, " for ", image.width, "x", image.height, " BGR8")};
  return {};
}

int remaining_ms(std::chrono::steady_clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
      deadline - std::chrono::steady_clock::now());
  return static_cast<int>(std::max<int64_t>(0, left.count()));
}

}  // namespace

std::string encode_camera_header(const StereoFrame& frame) {
  std::string header;
  header.reserve(kCameraStreamHeaderSize);
  put(header, kCameraStreamMagic, 4);
  put(header, kCameraStreamVersion, 2);
  put(header, kCameraStreamHeaderSize, 2);
  put(header, static_cast<uint64_t>(frame.timestamp_ns), 8);
  put(header, frame.sequence, 8);
  put(header, static_cast<uint32_t>(frame.left.width), 4);
  put(header, static_cast<uint32_t>(frame.left.height), 4);
  put(header, static_cast<uint32_t>(frame.right.width), 4);
  put(header, static_cast<uint32_t>(frame.right.height), 4);
  put(header, frame.left.bgr.size() + frame.right.bgr.size(), 8);
  return header;
}

Result<CameraStreamSender> CameraStreamSender::connect(const std::string& path) {
  auto fd = connect_unix(path, SOCK_STREAM);
  if (!fd) return Error{cat("camera stream: ", fd.error().message)};
  return CameraStreamSender(std::move(*fd));
}

Status CameraStreamSender::send(const StereoFrame& frame, int timeout_ms) {
  if (Status ok = check_image("left", frame.left); !ok) return ok;
  if (Status ok = check_image("right", frame.right); !ok) return ok;
  const std::string header = encode_camera_header(frame);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  const std::pair<const uint8_t*, size_t> parts[] = {
      {reinterpret_cast<const uint8_t*>(header.data()), header.size()},
      {frame.left.bgr.data(), frame.left.bgr.size()},
      {frame.right.bgr.data(), frame.right.bgr.size()},
  };
  for (const auto& [bytes, size] : parts) {
    size_t done = 0;
    while (done < size) {
      auto ready = wait_writable(socket_.get(), remaining_ms(deadline));
      if (!ready) return Error{cat("camera stream: ", ready.error().message)};
      if (!*ready)
        return Error{cat("camera stream: send timed out after ", timeout_ms, " ms (frame ",
                         frame.sequence, ")")};
      const ssize_t n =
          ::send(socket_.get(), bytes + done, size - done, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n < 0 && errno == EPIPE) return Error{"camera stream: send: receiver closed the stream"};
      if (n < 0) return Error{cat("camera stream: send: ", std::strerror(errno))};
      done += static_cast<size_t>(n);
    }
  }
  return {};
}

Result<CameraStreamReceiver> CameraStreamReceiver::connect(const std::string& path) {
  auto fd = connect_unix(path, SOCK_STREAM);
  if (!fd) return Error{cat("camera stream: ", fd.error().message)};
  return CameraStreamReceiver(std::move(*fd));
}

Status CameraStreamReceiver::read_exactly(uint8_t* bytes, size_t size, int timeout_ms,
                                          const char* what) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  size_t done = 0;
  while (done < size) {
    auto ready = wait_readable(socket_.get(), remaining_ms(deadline));
    if (!ready) return Error{cat("camera stream: ", ready.error().message)};
    if (!*ready)
      return Error{cat("camera stream: truncated ", what, ": ", done, " of ", size,
                       " bytes within ", timeout_ms, " ms")};
    const ssize_t n = ::recv(socket_.get(), bytes + done, size - done, MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n < 0) return Error{cat("camera stream: receive: ", std::strerror(errno))};
    if (n == 0)
      return Error{done == 0 && std::strcmp(what, "header") == 0
                       ? std::string("camera stream: sender closed the stream")
                       : cat("camera stream: sender closed the stream inside a ", what, " (", done,
                             " of ", size, " bytes)")};
    done += static_cast<size_t>(n);
  }
  return {};
}

Result<std::optional<StereoFrame>> CameraStreamReceiver::receive(int timeout_ms,
                                                                 int frame_timeout_ms) {
  if (!failure_.empty()) return Error{failure_};
  auto fail = [&](Error error) -> Result<std::optional<StereoFrame>> {
    failure_ = error.message;
    return error;
  };
  auto ready = wait_readable(socket_.get(), timeout_ms);
  if (!ready) return fail(Error{cat("camera stream: ", ready.error().message)});
  if (!*ready) return std::optional<StereoFrame>{};

  uint8_t header[kCameraStreamHeaderSize];
  if (Status ok = read_exactly(header, sizeof header, frame_timeout_ms, "header"); !ok)
    return fail(ok.error());
  auto bad = [&](const std::string& why) {
    return fail(Error{cat("camera stream: bad header: ", why)});
  };
  const uint32_t magic = static_cast<uint32_t>(get(header, 4));
  if (magic != kCameraStreamMagic)
    return bad(cat("magic 0x", std::hex, magic, ", expected 0x", kCameraStreamMagic));
  const uint16_t version = static_cast<uint16_t>(get(header + 4, 2));
  if (version != kCameraStreamVersion)
    return bad(cat("version ", version, ", this build reads version ", kCameraStreamVersion));
  const uint16_t header_size = static_cast<uint16_t>(get(header + 6, 2));
  if (header_size != kCameraStreamHeaderSize)
    return bad(cat("header size ", header_size, ", expected ", kCameraStreamHeaderSize));
  StereoFrame frame;
  frame.timestamp_ns = static_cast<int64_t>(get(header + 8, 8));
  frame.sequence = get(header + 16, 8);
  const char* names[] = {"left width", "left height", "right width", "right height"};
  uint32_t sides[4];
  for (int i = 0; i < 4; ++i) {
    sides[i] = static_cast<uint32_t>(get(header + 24 + 4 * i, 4));
    if (sides[i] < 1 || sides[i] > static_cast<uint32_t>(kCameraStreamMaxSide))
      return bad(cat(names[i], " ", sides[i], " outside 1..", kCameraStreamMaxSide));
  }
  const uint64_t payload = get(header + 40, 8);
  const uint64_t expected = 3 * (uint64_t{sides[0]} * sides[1] + uint64_t{sides[2]} * sides[3]);
  if (payload != expected)
    return bad(cat("payload bytes ", payload, ", expected ", expected, " for ", sides[0], "x",
                   sides[1], " + ", sides[2], "x", sides[3], " BGR8"));
  frame.left =
      RawImage{int(sides[0]), int(sides[1]), std::vector<uint8_t>(size_t(sides[0]) * sides[1] * 3)};
  frame.right =
      RawImage{int(sides[2]), int(sides[3]), std::vector<uint8_t>(size_t(sides[2]) * sides[3] * 3)};
  if (Status ok = read_exactly(frame.left.bgr.data(), frame.left.bgr.size(), frame_timeout_ms,
                               "left image");
      !ok)
    return fail(ok.error());
  if (Status ok = read_exactly(frame.right.bgr.data(), frame.right.bgr.size(), frame_timeout_ms,
                               "right image");
      !ok)
    return fail(ok.error());
  return std::optional<StereoFrame>{std::move(frame)};
}

Result<CameraStreamServer> CameraStreamServer::listen(const std::string& path) {
  auto listener = UnixListener::listen(path, SOCK_STREAM);
  if (!listener) return Error{cat("camera stream: ", listener.error().message)};
  return CameraStreamServer(std::move(*listener));
}

}  // namespace unfurl::hw
