#pragma once
// Helpers for the link tests: decode a byte stream into a list of events with any chunking.
#include <cstdint>
#include <vector>

#include "gpsplace/link.hpp"
#include "gpsplace/rng.hpp"

namespace gpsplace::testing_util {

struct Decoded {
  LinkEventKind kind = LinkEventKind::kNone;
  LinkError error = LinkError::kNone;
  uint8_t type = 0;
  uint16_t sequence = 0;
  std::vector<uint8_t> payload;
  uint32_t stored_crc = 0;  // the 4 bytes after the payload in the decoder's buffer
  LinkFrame view() const {
    return LinkFrame{kLinkProtocolVersion, type, sequence, static_cast<uint16_t>(payload.size()), payload.data()};
  }
};

// Feeds `bytes` in pieces whose sizes come from `next_chunk()` and records every event.
template <typename NextChunk>
std::vector<Decoded> decode_with(const std::vector<uint8_t>& bytes, NextChunk next_chunk) {
  LinkDecoder decoder;
  link_decoder_init(&decoder);
  std::vector<Decoded> out;
  size_t offset = 0;
  while (offset < bytes.size()) {
    size_t n = next_chunk();
    if (n > bytes.size() - offset) n = bytes.size() - offset;
    size_t used = 0;
    for (;;) {
      LinkEvent e;
      used += link_decoder_feed(&decoder, bytes.data() + offset + used, n - used, &e);
      if (e.kind == LinkEventKind::kNone) break;
      Decoded d;
      d.kind = e.kind;
      d.error = e.error;
      if (e.kind == LinkEventKind::kFrame) {
        d.type = e.frame.type;
        d.sequence = e.frame.sequence;
        // Constructed, not assign()ed into the empty vector: GCC 12 warns (-Wnonnull, a false
        // positive) about the latter's memmove into a null data pointer.
        d.payload = std::vector<uint8_t>(e.frame.payload, e.frame.payload + e.frame.payload_size);
        const uint8_t* crc = e.frame.payload + e.frame.payload_size;
        d.stored_crc = static_cast<uint32_t>(crc[0]) | (static_cast<uint32_t>(crc[1]) << 8) |
                       (static_cast<uint32_t>(crc[2]) << 16) | (static_cast<uint32_t>(crc[3]) << 24);
      }
      out.push_back(std::move(d));
    }
    offset += n;
  }
  return out;
}

inline std::vector<Decoded> decode_all(const std::vector<uint8_t>& bytes, size_t chunk) {
  return decode_with(bytes, [chunk] { return chunk; });
}

inline std::vector<Decoded> decode_random_chunks(const std::vector<uint8_t>& bytes, Rng* rng) {
  return decode_with(bytes, [rng] { return static_cast<size_t>(1 + rng_next_u32(rng) % 40); });
}

}  // namespace gpsplace::testing_util
