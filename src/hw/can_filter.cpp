#include "unfurl/hw/can_filter.hpp"

namespace unfurl::hw {

CanFilter exact_standard_id(uint32_t id) {
  return CanFilter{id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
}

bool filter_matches(const CanFilter& filter, uint32_t raw_can_id) {
  const bool inverted = filter.can_id & CAN_INV_FILTER;
  uint32_t mask = filter.can_mask & ~CAN_ERR_FLAG;
  uint32_t id = filter.can_id & ~CAN_INV_FILTER;
  // As the kernel: a filter asking for standard frames compares only the 11 id bits (plus flags).
  if ((mask & CAN_EFF_FLAG) && !(id & CAN_EFF_FLAG))
    mask &= CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
  id &= mask;
  const bool equal = (raw_can_id & mask) == id;
  return inverted ? !equal : equal;
}

bool passes(std::span<const CanFilter> filters, uint32_t error_mask, const CanFrame& frame) {
  if (frame.error) return (frame.id & error_mask & CAN_ERR_MASK) != 0;
  const uint32_t raw = raw_can_id(frame);
  for (const CanFilter& filter : filters)
    if (filter_matches(filter, raw)) return true;
  return false;
}

}  // namespace unfurl::hw
