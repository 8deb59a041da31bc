// Receive filters with the kernel's CAN_RAW_FILTER / CAN_RAW_ERR_FILTER semantics, so the
// loopback transport filters exactly like a raw CAN socket (net/can/af_can.c, can_rcv_filter).
#pragma once

#include <cstdint>
#include <span>

#include "unfurl/hw/can_frame.hpp"

namespace unfurl::hw {

// As struct can_filter: a frame matches when (raw_can_id & can_mask) == (can_id & can_mask);
// CAN_INV_FILTER in can_id inverts the test. can_id/can_mask may carry CAN_EFF_FLAG and
// CAN_RTR_FLAG to select frame kinds. CAN_ERR_FLAG in a mask is ignored: error frames are
// selected only by the error mask.
struct CanFilter {
  uint32_t can_id = 0;
  uint32_t can_mask = 0;
};

// A filter that passes exactly one standard (11-bit) id, data frames only.
CanFilter exact_standard_id(uint32_t id);

bool filter_matches(const CanFilter& filter, uint32_t raw_can_id);

// The kernel default after socket(): one filter {0, 0} (everything), no error frames.
// Data frames pass when any filter matches (no filters: none pass); error frames pass when their
// class bits intersect `error_mask`.
bool passes(std::span<const CanFilter> filters, uint32_t error_mask, const CanFrame& frame);

}  // namespace unfurl::hw
