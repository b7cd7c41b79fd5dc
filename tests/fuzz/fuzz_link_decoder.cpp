// libFuzzer harness: the controller-link decoder (link.hpp) over hostile byte streams.
//
// The input is a byte stream. It is decoded twice: in one call sequence over all bytes, and in
// chunks whose sizes come from the stream itself (1..17 bytes); the two event sequences must
// be equal (the decoder is documented to be chunking-invariant). Every delivered frame is
// parsed with the reader of its type; a frame that parses is written back with the matching
// writer, and writing what that re-reads gives the same bytes again (read/write agree).
// The custom mutator repairs the CRC of frame-shaped byte runs in half of the mutants, so that
// mutations reach the typed payload readers instead of stopping at the checksum.
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <vector>

#include "gpsplace/blob.hpp"
#include "gpsplace/crc32.hpp"
#include "gpsplace/link.hpp"

#ifndef GPSPLACE_FUZZ_REPLAY
extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);
#endif

namespace {

using namespace gpsplace;

#define FUZZ_CHECK(cond, what)                                                       \
  do {                                                                               \
    if (!(cond)) {                                                                   \
      fprintf(stderr, "fuzz_link_decoder: invariant failed: %s (%s)\n", what, #cond); \
      abort();                                                                       \
    }                                                                                \
  } while (0)

struct Event {
  LinkEventKind kind;
  LinkError error;
  uint8_t type;
  uint16_t sequence;
  std::vector<uint8_t> payload;
  bool operator==(const Event& o) const {
    return kind == o.kind && error == o.error && type == o.type && sequence == o.sequence &&
           payload == o.payload;
  }
};

Event record(const LinkEvent& e) {
  Event r{e.kind, e.error, 0, 0, {}};
  if (e.kind == LinkEventKind::kFrame) {
    FUZZ_CHECK(e.frame.payload_size <= kLinkMaxPayload, "payload_size bounded");
    FUZZ_CHECK(e.frame.version == kLinkProtocolVersion, "delivered frames have our version");
    r.type = e.frame.type;
    r.sequence = e.frame.sequence;
    r.payload.assign(e.frame.payload, e.frame.payload + e.frame.payload_size);
  } else {
    FUZZ_CHECK(e.error != LinkError::kNone, "a rejection names its error");
  }
  return r;
}

// Feeds `size` bytes in chunks (chunk == 0: all at once) and returns the events.
std::vector<Event> decode(const uint8_t* data, size_t size, bool chunked) {
  static LinkDecoder decoder;  // large: keep it off the stack
  link_decoder_init(&decoder);
  std::vector<Event> events;
  size_t at = 0, guard = 0;
  while (at < size || !chunked) {
    size_t chunk = size - at;
    if (chunked) {
      const size_t want = 1 + data[at] % 17;
      chunk = want < chunk ? want : chunk;
    }
    size_t used = 0;
    for (;;) {
      LinkEvent e;
      memset(&e, 0, sizeof e);
      const size_t n = link_decoder_feed(&decoder, data + at + used, chunk - used, &e);
      FUZZ_CHECK(n <= chunk - used, "consumed at most what was given");
      used += n;
      if (e.kind == LinkEventKind::kNone) {
        FUZZ_CHECK(used == chunk, "kNone only when every byte is consumed");
        break;
      }
      events.push_back(record(e));
      FUZZ_CHECK(++guard < 4 * size + 16, "the decoder makes progress");
    }
    at += chunk;
    if (!chunked) break;
  }
  FUZZ_CHECK(decoder.stats.bytes_in == size, "every byte counted");
  FUZZ_CHECK(decoder.fill <= kLinkMaxFrame, "buffer bounded");
  return events;
}

LinkFrame frame_of(const Event& e) {
  return LinkFrame{kLinkProtocolVersion, e.type, e.sequence, static_cast<uint16_t>(e.payload.size()),
                   e.payload.data()};
}

// The frame of `bytes` (a whole encoded frame) as a LinkFrame.
LinkFrame parse_encoded(const uint8_t* bytes, size_t size) {
  FUZZ_CHECK(size >= kLinkOverhead, "writer output holds a frame");
  const uint16_t payload = read_u16_le(bytes + 6);
  FUZZ_CHECK(size == kLinkOverhead + payload, "writer output size");
  FUZZ_CHECK(crc32_update(0, bytes, kLinkHeaderSize + payload) == read_u32_le(bytes + kLinkHeaderSize + payload),
             "writer CRC");
  return LinkFrame{bytes[2], bytes[3], read_u16_le(bytes + 4), payload, bytes + kLinkHeaderSize};
}

// Reads f as type T, writes it back, reads and writes again: the two encodings must agree.
template <typename Msg, typename Read, typename Write>
void roundtrip(const LinkFrame& f, Read read, Write write) {
  Msg m;
  memset(&m, 0, sizeof m);
  if (read(f, &m) != LinkError::kNone) return;
  static uint8_t a[kLinkMaxFrame], b[kLinkMaxFrame];
  const size_t na = write(m, f.sequence, a, sizeof a);
  FUZZ_CHECK(na != 0, "a message that parses can be written");
  const LinkFrame fa = parse_encoded(a, na);
  FUZZ_CHECK(fa.type == f.type && fa.payload_size == f.payload_size, "same type and size");
  Msg m2;
  memset(&m2, 0, sizeof m2);
  FUZZ_CHECK(read(fa, &m2) == LinkError::kNone, "written message parses");
  const size_t nb = write(m2, f.sequence, b, sizeof b);
  FUZZ_CHECK(nb == na && memcmp(a, b, na) == 0, "read/write agree");
}

void parse(const Event& e) {
  const LinkFrame f = frame_of(e);
  switch (static_cast<LinkType>(f.type)) {
    case LinkType::kHello: roundtrip<LinkHello>(f, link_read_hello, link_write_hello); break;
    case LinkType::kHelloReply:
      roundtrip<LinkHelloReply>(f, link_read_hello_reply, link_write_hello_reply);
      break;
    case LinkType::kArm: roundtrip<LinkArm>(f, link_read_arm, link_write_arm); break;
    case LinkType::kSensorFrame:
      roundtrip<LinkSensorFrame>(f, link_read_sensor_frame, link_write_sensor_frame);
      break;
    case LinkType::kImageChunk: {
      LinkImageChunk m;
      if (link_read_image_chunk(f, &m) == LinkError::kNone) {
        FUZZ_CHECK(m.data >= f.payload && m.data + m.data_size <= f.payload + f.payload_size,
                   "chunk data inside the payload");
        FUZZ_CHECK(m.chunk_index < m.chunk_count, "chunk index in range");
        FUZZ_CHECK(static_cast<uint64_t>(m.byte_offset) + m.data_size <=
                       static_cast<uint64_t>(m.width) * m.height * m.channels,
                   "chunk inside its image");
        static uint8_t out[kLinkMaxFrame];
        FUZZ_CHECK(link_write_image_chunk(m, f.sequence, out, sizeof out) == kLinkOverhead + f.payload_size,
                   "image chunk re-encodes");
      }
      break;
    }
    case LinkType::kSetpoint: roundtrip<LinkSetpoint>(f, link_read_setpoint, link_write_setpoint); break;
    case LinkType::kStatus: roundtrip<LinkStatus>(f, link_read_status, link_write_status); break;
    case LinkType::kFault: roundtrip<LinkFault>(f, link_read_fault, link_write_fault); break;
    case LinkType::kDisarm:
    case LinkType::kStatusRequest:
      if (link_read_empty(f) == LinkError::kNone) FUZZ_CHECK(f.payload_size == 0, "empty payload");
      break;
    default:
      FUZZ_CHECK(!link_type_known(f.type), "unknown type");
      break;
  }
}

}  // namespace

// Not part of the replay build (tests/badinput), which calls the entry point directly.
#ifndef GPSPLACE_FUZZ_REPLAY
extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size,
                                          unsigned int seed) {
  size = LLVMFuzzerMutate(data, size, max_size);
  if (seed % 2 == 0) return size;
  for (size_t at = 0; at + kLinkOverhead <= size; ++at) {
    if (data[at] != kLinkSync0 || data[at + 1] != kLinkSync1) continue;
    const uint32_t payload = read_u16_le(data + at + 6);
    if (payload > kLinkMaxPayload || at + kLinkOverhead + payload > size) continue;
    write_u32_le(data + at + kLinkHeaderSize + payload, crc32_update(0, data + at, kLinkHeaderSize + payload));
    at += kLinkOverhead + payload - 1;
  }
  return size;
}
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<Event> whole = decode(data, size, false);
  const std::vector<Event> chunked = decode(data, size, true);
  FUZZ_CHECK(whole.size() == chunked.size(), "same number of events whatever the chunking");
  for (size_t i = 0; i < whole.size(); ++i) FUZZ_CHECK(whole[i] == chunked[i], "same events whatever the chunking");
  for (const Event& e : whole) {
    if (e.kind == LinkEventKind::kFrame) parse(e);
  }
  return 0;
}
