#include "unfurl/hw/can_bus.hpp"

#include <algorithm>

#include "unfurl/core/log.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::hw {

CanBus::CanBus(std::unique_ptr<CanTransport> transport, CanBusOptions options, NowNs now_ns)
    : transport_(std::move(transport)),
      transport_name_(transport_->name()),
      options_(options),
      now_ns_(std::move(now_ns)) {
  next_heartbeat_ns_ = now_ns_();
}

CanBus::~CanBus() {
  stop();
}

Status CanBus::start() {
  if (running()) return Error{cat(transport_name_, ": bus already started")};
  const uint32_t kinds = CAN_EFF_FLAG | CAN_RTR_FLAG;
  const CanFilter reports[] = {
      {kDriveFaultBase, 0x7E0 | kinds},    // 0x080..0x09F
      {kJointStateBase, 0x7C0 | kinds},    // 0x180..0x1BF
      {kGripperStateBase, 0x7E0 | kinds},  // 0x1C0..0x1DF
  };
  if (Status ok = transport_->set_filters(reports); !ok) return ok;
  stop_requested_ = false;
  thread_ = std::thread([this] { thread_main(); });
  return {};
}

void CanBus::stop() {
  stop_requested_ = true;
  if (thread_.joinable()) thread_.join();
}

void CanBus::thread_main() {
  while (!stop_requested_.load()) {
    // Short waits so stop() returns promptly; a latched failure ends the thread (health() keeps
    // reporting it) instead of spinning on a dead transport.
    if (Status ok = run_once(options_.heartbeat_period_ms); !ok) {
      log::error(ok.error().message);
      return;
    }
  }
}

Status CanBus::latch(const Error& error) {
  std::lock_guard lock(mutex_);
  if (!failure_) failure_ = error;
  return *failure_;
}

Status CanBus::run_once(int timeout_ms) {
  if (Status ok = bus_health(); !ok) return ok;
  int64_t now = now_ns_();
  if (now >= next_heartbeat_ns_) {
    auto frame = encode(Heartbeat{heartbeat_counter_.load()});
    if (Status ok = transport_->send(*frame); !ok) return latch(ok.error());
    ++heartbeat_counter_;
    next_heartbeat_ns_ += int64_t{options_.heartbeat_period_ms} * 1'000'000;
    if (next_heartbeat_ns_ <= now)
      next_heartbeat_ns_ = now + int64_t{options_.heartbeat_period_ms} * 1'000'000;
  }
  const int64_t until_heartbeat_ms = (next_heartbeat_ns_ - now + 999'999) / 1'000'000;
  const int wait_ms = static_cast<int>(std::clamp<int64_t>(until_heartbeat_ms, 0, timeout_ms));
  auto frame = transport_->receive(wait_ms);
  if (!frame) return latch(frame.error());
  if (*frame) dispatch(**frame, now_ns_());
  // Drain what is already queued without waiting, so reports never pile up behind heartbeats.
  for (int i = 0; i < 64; ++i) {
    auto more = transport_->receive(0);
    if (!more) return latch(more.error());
    if (!*more) break;
    dispatch(**more, now_ns_());
  }
  return {};
}

void CanBus::dispatch(const CanFrame& frame, int64_t now) {
  auto message = decode(frame);
  std::lock_guard lock(mutex_);
  if (!message) {
    ++malformed_count_;
    last_malformed_ = message.error().message;
    return;
  }
  if (const auto* state = std::get_if<JointState>(&*message)) {
    nodes_[state->node].joint = JointReport{*state, now};
  } else if (const auto* state = std::get_if<GripperState>(&*message)) {
    nodes_[state->node].gripper = GripperReport{*state, now};
  } else if (const auto* fault = std::get_if<DriveFault>(&*message)) {
    auto& faults = nodes_[fault->node].active_faults;
    std::erase_if(faults, [&](const DriveFault& f) { return f.code == fault->code; });
    if (fault->active) faults.push_back(*fault);
  }
}

Status CanBus::send(const Message& message) {
  auto frame = encode(message);
  if (!frame) return frame.error();
  if (Status ok = bus_health(); !ok) return ok;
  if (Status ok = transport_->send(*frame); !ok) return latch(ok.error());
  return {};
}

Status CanBus::estop(EStopSource source) {
  // Not gated on bus_health: an e-stop is always attempted.
  auto frame = encode(EStop{source});
  return transport_->send(*frame);
}

Status CanBus::reset_estop() {
  return send(EStopReset{});
}

void CanBus::watch(uint8_t node) {
  assert(node >= 1 && node <= kLastNode);
  std::lock_guard lock(mutex_);
  if (!nodes_[node].watched) nodes_[node].watched_since_ns = now_ns_();
  nodes_[node].watched = true;
}

void CanBus::unwatch(uint8_t node) {
  assert(node >= 1 && node <= kLastNode);
  std::lock_guard lock(mutex_);
  nodes_[node].watched = false;
}

std::optional<CanBus::JointReport> CanBus::joint_report(uint8_t node) const {
  if (node > kLastNode) return std::nullopt;
  std::lock_guard lock(mutex_);
  return nodes_[node].joint;
}

std::optional<CanBus::GripperReport> CanBus::gripper_report(uint8_t node) const {
  if (node > kLastNode) return std::nullopt;
  std::lock_guard lock(mutex_);
  return nodes_[node].gripper;
}

std::optional<Error> CanBus::stale_locked(uint8_t node, int64_t now, bool pending_ok) const {
  const std::string who = node_name(node);
  if (failure_) return Error{cat(who, ": bus failed: ", failure_->message)};
  const Node& n = nodes_[node];
  const int64_t last = n.joint ? n.joint->received_ns : n.gripper ? n.gripper->received_ns : -1;
  const int64_t deadline_ns = int64_t{options_.state_deadline_ms} * 1'000'000;
  const bool overdue = n.watched && now - std::max(last, n.watched_since_ns) > deadline_ns;
  if (last < 0) {
    if (overdue || !n.watched)
      return Error{
          cat(who, ": no state report within the ", options_.state_deadline_ms, " ms deadline")};
    if (!pending_ok) return Error{cat(who, ": no state report yet")};
    return std::nullopt;
  }
  if (overdue)
    return Error{cat(who, ": no state report for ", (now - last) / 1'000'000, " ms (deadline ",
                     options_.state_deadline_ms, " ms)")};
  return std::nullopt;
}

Status CanBus::report_status(uint8_t node) const {
  if (node < 1 || node > kLastNode) return Error{cat(node_name(node), ": not a drive")};
  const int64_t now = now_ns_();
  std::lock_guard lock(mutex_);
  if (auto stale = stale_locked(node, now, false)) return *stale;
  return {};
}

Status CanBus::node_health(uint8_t node) const {
  if (node < 1 || node > kLastNode) return Error{cat(node_name(node), ": not a drive")};
  const int64_t now = now_ns_();
  std::lock_guard lock(mutex_);
  if (auto stale = stale_locked(node, now, true)) return *stale;
  const std::string who = node_name(node);
  const Node& n = nodes_[node];
  if (!n.active_faults.empty()) {
    std::string faults;
    for (const DriveFault& f : n.active_faults)
      faults += (faults.empty() ? "" : ", ") + fault_name(f.code);
    return Error{cat(who, ": drive reports fault: ", faults)};
  }
  if (n.joint && (n.joint->state.status & (kJointFaulted | kJointEStopLatched)))
    return Error{cat(
        who, n.joint->state.status & kJointEStopLatched ? ": e-stop latched" : ": drive faulted")};
  if (n.gripper && (n.gripper->state.status & (kGripperFaulted | kGripperEStopLatched)))
    return Error{cat(who, n.gripper->state.status & kGripperEStopLatched ? ": e-stop latched"
                                                                         : ": drive faulted")};
  return {};
}

Status CanBus::bus_health() const {
  std::lock_guard lock(mutex_);
  if (failure_) return *failure_;
  return {};
}

size_t CanBus::malformed_frames() const {
  std::lock_guard lock(mutex_);
  return malformed_count_;
}

std::string CanBus::last_malformed() const {
  std::lock_guard lock(mutex_);
  return last_malformed_;
}

}  // namespace unfurl::hw
