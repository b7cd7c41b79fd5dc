// Host end of the link (link_peer.hpp).
#include "hil/link_peer.hpp"

#include <poll.h>
#include <unistd.h>

#include <cerrno>

namespace gpsplace::hil {

LinkFrame ReceivedFrame::view() const {
  LinkFrame f;
  f.version = kLinkProtocolVersion;
  f.type = type;
  f.sequence = sequence;
  f.payload_size = static_cast<uint16_t>(payload.size());
  f.payload = payload.data();
  return f;
}

LinkPeer::LinkPeer(int read_fd, int write_fd)
    : read_fd_(read_fd), write_fd_(write_fd), decoder_(std::make_unique<LinkDecoder>()) {
  link_decoder_init(decoder_.get());
}

bool LinkPeer::send(const std::vector<uint8_t>& frame) {
  const uint8_t* p = frame.data();
  size_t left = frame.size();
  while (left > 0) {
    const ssize_t put = ::write(write_fd_, p, left);
    if (put < 0) {
      if (errno == EINTR) continue;
      closed_ = true;
      return false;
    }
    p += put;
    left -= static_cast<size_t>(put);
  }
  frames_sent_ += 1;
  return true;
}

bool LinkPeer::receive(Clock::time_point deadline, ReceivedFrame* out) {
  for (;;) {
    // Decode what is already here first (possibly several frames from one read).
    LinkEvent event;
    for (;;) {
      pending_used_ += link_decoder_feed(decoder_.get(), pending_.data() + pending_used_,
                                         pending_.size() - pending_used_, &event);
      if (event.kind == LinkEventKind::kNone) break;
      if (event.kind == LinkEventKind::kRejected) {
        rx_rejected_ += 1;
        continue;
      }
      out->type = event.frame.type;
      out->sequence = event.frame.sequence;
      out->payload.assign(event.frame.payload, event.frame.payload + event.frame.payload_size);
      frames_received_ += 1;
      return true;
    }
    pending_.clear();
    pending_used_ = 0;
    if (closed_) return false;
    const auto now = Clock::now();
    if (now >= deadline) return false;
    const auto wait_ms = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count() + 1;
    pollfd pfd{read_fd_, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(wait_ms));
    if (ready < 0) {
      if (errno == EINTR) continue;
      closed_ = true;
      return false;
    }
    if (ready == 0) continue;
    uint8_t buf[4096];
    const ssize_t got = ::read(read_fd_, buf, sizeof buf);
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      closed_ = true;
      return false;
    }
    if (got == 0) {
      closed_ = true;
      return false;
    }
    pending_.assign(buf, buf + got);
  }
}

}  // namespace gpsplace::hil
