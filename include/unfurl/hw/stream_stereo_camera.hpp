// A StereoCamera fed by a camera stream (camera_stream.hpp): a thread, running while active,
// receives pairs and keeps the newest. The stream failing, or no new pair for stale_after_ms,
// is a fault (health()).
#pragma once

#include <atomic>
#include <mutex>
#include <optional>
#include <thread>

#include "unfurl/hw/camera_stream.hpp"
#include "unfurl/hw/stereo_camera.hpp"

namespace unfurl::hw {

class StreamStereoCamera final : public StereoCamera {
 public:
  StreamStereoCamera(std::string name, CameraStreamReceiver receiver, int stale_after_ms = 1000);
  ~StreamStereoCamera() override;

  Result<StereoFrame> latest_frame() const override;
  Status health() const override;
  uint64_t frames_received() const { return frames_received_.load(); }

 private:
  Status on_activate() override;
  Status on_deactivate() override;
  void thread_main();

  CameraStreamReceiver receiver_;
  int stale_after_ms_;
  mutable std::mutex mutex_;
  std::optional<StereoFrame> latest_;
  std::optional<Error> failure_;
  int64_t last_frame_ns_ = 0;
  std::atomic<uint64_t> frames_received_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace unfurl::hw
