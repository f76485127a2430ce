#pragma once
// A SocketCAN raw socket for one node: bound to one interface, receiving only the node's command id
// and error frames, non-blocking. Linux only. Errors come back as text (no exceptions).
#include <cstdint>
#include <string>

#include "emb/can/frames.hpp"

namespace emb::can {

struct RxFrame {
  Frame frame;
  bool error_frame = false;
  std::uint32_t error_class = 0;  // can_id & CAN_ERR_MASK for an error frame
  bool extended_or_rtr = false;   // not ours even if the filter let it through
};

class SocketCan {
 public:
  SocketCan() = default;
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;
  ~SocketCan();
  // Empty string on success, else one line naming the problem.
  // Receives frames with command_id and, when sync_id is not 0, sync_id (BrakeFreshnessSync).
  [[nodiscard]] std::string open(const std::string& iface, std::uint16_t command_id, std::uint16_t sync_id = 0);
  // 1: a frame was read; 0: nothing pending; -1: error (errno text in `error`).
  int receive(RxFrame& out, std::string& error);
  // false when the kernel refused it (e.g. ENOBUFS on a full queue); error says why.
  bool send(const Frame& f, std::string& error);

 private:
  int fd_ = -1;
};

}  // namespace emb::can
