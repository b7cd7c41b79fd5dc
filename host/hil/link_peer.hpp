#pragma once
// The host end of the controller link over a pair of file descriptors: sends frames, and
// decodes what arrives with the same decoder the controller uses, waiting with deadlines.
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "gpsplace/link.hpp"

namespace gpsplace::hil {

using Clock = std::chrono::steady_clock;

struct ReceivedFrame {
  uint8_t type = 0;
  uint16_t sequence = 0;
  std::vector<uint8_t> payload;
  // A LinkFrame view of this copy (valid while the object lives).
  LinkFrame view() const;
};

class LinkPeer {
 public:
  LinkPeer(int read_fd, int write_fd);
  // Writes the whole frame; false if the stream is gone.
  bool send(const std::vector<uint8_t>& frame);
  // The next frame with a good CRC, waiting until `deadline`; false on timeout or end of
  // stream (see closed()). Rejected bytes are counted in rx_rejected().
  bool receive(Clock::time_point deadline, ReceivedFrame* out);
  uint16_t next_sequence() { return sequence_++; }
  bool closed() const { return closed_; }
  uint32_t rx_rejected() const { return rx_rejected_; }
  uint64_t frames_sent() const { return frames_sent_; }
  uint64_t frames_received() const { return frames_received_; }

 private:
  int read_fd_, write_fd_;
  std::unique_ptr<LinkDecoder> decoder_;
  std::vector<uint8_t> pending_;  // bytes read but not yet fed
  size_t pending_used_ = 0;
  uint16_t sequence_ = 0;
  bool closed_ = false;
  uint32_t rx_rejected_ = 0;
  uint64_t frames_sent_ = 0, frames_received_ = 0;
};

}  // namespace gpsplace::hil
