// Stereo frame pairs over a local stream socket (the world's rendered head camera, or a capture
// process): each pair is one 48-byte header followed by the left then the right BGR8 image.
// Header, little-endian:
//   u32 magic 'UFCS' (0x53434655)  u16 version (1)  u16 header size (48)
//   i64 timestamp_ns  u64 sequence
//   u32 left width  u32 left height  u32 right width  u32 right height
//   u64 payload bytes (= 3 × (left w·h + right w·h))
// A bad header (magic, version, sizes, payload mismatch) is an error value naming the field and
// value; the stream cannot resynchronise after one, so the receiver then stays failed.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "unfurl/core/result.hpp"
#include "unfurl/hw/stereo_frame.hpp"
#include "unfurl/hw/unix_socket.hpp"

namespace unfurl::hw {

inline constexpr uint32_t kCameraStreamMagic = 0x53434655;  // "UFCS" in little-endian bytes
inline constexpr uint16_t kCameraStreamVersion = 1;
inline constexpr size_t kCameraStreamHeaderSize = 48;
inline constexpr int kCameraStreamMaxSide = 8192;

// The header bytes for a frame (exposed for tests of the receiver's checks).
std::string encode_camera_header(const StereoFrame& frame);

class CameraStreamSender {
 public:
  explicit CameraStreamSender(UniqueFd socket) : socket_(std::move(socket)) {}
  static Result<CameraStreamSender> connect(const std::string& path);
  // Refuses images whose byte count is not width × height × 3 or whose sides are outside
  // 1..kCameraStreamMaxSide. Blocks until the whole pair is written or timeout_ms passes.
  Status send(const StereoFrame& frame, int timeout_ms = 2000);

 private:
  UniqueFd socket_;
};

class CameraStreamReceiver {
 public:
  explicit CameraStreamReceiver(UniqueFd socket) : socket_(std::move(socket)) {}
  static Result<CameraStreamReceiver> connect(const std::string& path);
  // nullopt when no frame starts within timeout_ms; once a header arrives the rest of the frame
  // must follow within frame_timeout_ms. Errors (bad header, peer closed, truncated frame) are
  // latched: every later call returns the same error.
  Result<std::optional<StereoFrame>> receive(int timeout_ms, int frame_timeout_ms = 2000);

 private:
  Status read_exactly(uint8_t* bytes, size_t size, int timeout_ms, const char* what);

  UniqueFd socket_;
  std::string failure_;  // empty while the stream is good (an optional<Error> here trips
                         // g++ 12's -Wmaybe-uninitialized at -O1)
};

class CameraStreamServer {
 public:
  static Result<CameraStreamServer> listen(const std::string& path);
  Result<UniqueFd> accept(int timeout_ms) { return listener_.accept(timeout_ms); }

 private:
  explicit CameraStreamServer(UnixListener listener) : listener_(std::move(listener)) {}
  UnixListener listener_;
};

}  // namespace unfurl::hw
