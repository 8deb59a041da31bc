#include "unfurl/hw/can_transport.hpp"

#include <linux/can/error.h>

#include <vector>

#include "unfurl/core/strings.hpp"

namespace unfurl::hw {

uint32_t default_error_mask() {
  return CAN_ERR_TX_TIMEOUT | CAN_ERR_BUSOFF;
}

std::string describe_error_frame(const CanFrame& frame) {
  std::vector<std::string> parts;
  const uint32_t id = frame.id;
  auto byte = [&](int i) -> uint8_t { return i < frame.len ? frame.data[i] : 0; };
  if (id & CAN_ERR_TX_TIMEOUT) parts.push_back("tx timeout");
  if (id & CAN_ERR_LOSTARB) parts.push_back(cat("lost arbitration at bit ", int(byte(0))));
  if (id & CAN_ERR_CRTL) {
    const uint8_t c = byte(1);
    std::string detail;
    auto add = [&](uint8_t bit, const char* text) {
      if (c & bit) detail += cat(detail.empty() ? "" : ", ", text);
    };
    add(CAN_ERR_CRTL_RX_OVERFLOW, "rx overflow");
    add(CAN_ERR_CRTL_TX_OVERFLOW, "tx overflow");
    add(CAN_ERR_CRTL_RX_WARNING, "rx warning");
    add(CAN_ERR_CRTL_TX_WARNING, "tx warning");
    add(CAN_ERR_CRTL_RX_PASSIVE, "rx error-passive");
    add(CAN_ERR_CRTL_TX_PASSIVE, "tx error-passive");
    add(CAN_ERR_CRTL_ACTIVE, "back to error-active");
    parts.push_back(cat("controller problem (", detail.empty() ? "unspecified" : detail, ")"));
  }
  if (id & CAN_ERR_PROT) parts.push_back(cat("protocol violation (type ", int(byte(2)), ")"));
  if (id & CAN_ERR_TRX) parts.push_back("transceiver problem");
  if (id & CAN_ERR_ACK) parts.push_back("no ack on transmission");
  if (id & CAN_ERR_BUSOFF) parts.push_back("bus off");
  if (id & CAN_ERR_BUSERROR) parts.push_back("bus error");
  if (id & CAN_ERR_RESTARTED) parts.push_back("controller restarted");
  if (id & CAN_ERR_CNT)
    parts.push_back(cat("error counters tx ", int(byte(6)), " rx ", int(byte(7))));
  std::string text = "error frame:";
  for (size_t i = 0; i < parts.size(); ++i) text += (i ? "; " : " ") + parts[i];
  if (parts.empty()) text += cat(" unknown class bits 0x", std::hex, id);
  return text;
}

}  // namespace unfurl::hw
