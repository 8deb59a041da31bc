#include "unfurl/hw/stream_stereo_camera.hpp"

#include "unfurl/core/strings.hpp"
#include "unfurl/hw/clock.hpp"

namespace unfurl::hw {

StreamStereoCamera::StreamStereoCamera(std::string name, CameraStreamReceiver receiver,
                                       int stale_after_ms)
    : StereoCamera(std::move(name)),
      receiver_(std::move(receiver)),
      stale_after_ms_(stale_after_ms) {}

StreamStereoCamera::~StreamStereoCamera() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

Status StreamStereoCamera::on_activate() {
  {
    std::lock_guard lock(mutex_);
    if (failure_) return *failure_;
    last_frame_ns_ = steady_now_ns();
  }
  stop_ = false;
  thread_ = std::thread([this] { thread_main(); });
  return {};
}

Status StreamStereoCamera::on_deactivate() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  return {};
}

void StreamStereoCamera::thread_main() {
  while (!stop_.load()) {
    // Short waits so deactivate() returns promptly.
    auto frame = receiver_.receive(20);
    std::lock_guard lock(mutex_);
    if (!frame) {
      failure_ = frame.error();
      return;
    }
    if (*frame) {
      latest_ = std::move(**frame);
      last_frame_ns_ = steady_now_ns();
      ++frames_received_;
    }
  }
}

Result<StereoFrame> StreamStereoCamera::latest_frame() const {
  if (Status ok = require_active("latest_frame"); !ok) return ok.error();
  std::lock_guard lock(mutex_);
  if (failure_) return Error{cat(name(), ": ", failure_->message)};
  if (!latest_) return Error{cat(name(), ": no frame yet")};
  return *latest_;
}

Status StreamStereoCamera::health() const {
  if (lifecycle_state() != LifecycleState::active) return {};
  std::lock_guard lock(mutex_);
  if (failure_) return Error{cat(name(), ": ", failure_->message)};
  const int64_t silent_ms = (steady_now_ns() - last_frame_ns_) / 1'000'000;
  if (silent_ms > stale_after_ms_)
    return Error{
        cat(name(), ": no frame for ", silent_ms, " ms (deadline ", stale_after_ms_, " ms)")};
  return {};
}

}  // namespace unfurl::hw
