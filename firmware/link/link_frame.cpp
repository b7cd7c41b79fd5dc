// Link framing (link.hpp): the incremental decoder and the frame encoder.
#include <string.h>

#include "gpsplace/blob.hpp"
#include "gpsplace/crc32.hpp"
#include "gpsplace/link.hpp"

namespace gpsplace {
namespace {

constexpr uint32_t kVersionOffset = 2;
constexpr uint32_t kTypeOffset = 3;
constexpr uint32_t kSequenceOffset = 4;
constexpr uint32_t kPayloadSizeOffset = 6;

// Drops the first byte and everything up to the next kLinkSync0 (a possible frame start), then
// restarts the scan from the new first byte. Returns the bytes dropped.
uint32_t drop_to_next_sync(LinkDecoder* d) {
  uint32_t skip = 1;
  while (skip < d->fill && d->buffer[skip] != kLinkSync0) ++skip;
  memmove(d->buffer, d->buffer + skip, d->fill - skip);
  d->fill -= skip;
  d->scanned = 0;
  return skip;
}

void set_event(LinkEvent* event, LinkEventKind kind, LinkError error) {
  event->kind = kind;
  event->error = error;
  event->frame = LinkFrame{0, 0, 0, 0, nullptr};
}

// A byte that cannot start a frame (or the pair A5 xx) is skipped. The first skip after good
// data is reported once as kBadSync; skips that follow a rejection are part of its resync.
bool skip_garbage(LinkDecoder* d, LinkEvent* event) {
  d->stats.bytes_skipped += drop_to_next_sync(d);
  if (d->resyncing) return false;
  d->resyncing = true;
  set_event(event, LinkEventKind::kRejected, LinkError::kBadSync);
  return true;
}

bool reject(LinkDecoder* d, LinkError error, LinkEvent* event) {
  d->stats.bytes_skipped += drop_to_next_sync(d);
  d->resyncing = true;
  set_event(event, LinkEventKind::kRejected, error);
  return true;
}

// Checks buffer byte `d->scanned` against the frame layout; true when it produced an event.
//
// The version is checked only once the CRC holds (a frame of another protocol version is then
// reported as such and skipped whole). While resynchronising after a rejection, a candidate
// header with an impossible length is skipped silently: sync pairs occur by chance inside the
// payload of a rejected frame, and each would otherwise count as one more rejection.
bool examine_next(LinkDecoder* d, LinkEvent* event) {
  const uint32_t k = d->scanned++;
  const uint8_t* b = d->buffer;
  if (k == 0) return b[0] != kLinkSync0 ? skip_garbage(d, event) : false;
  if (k == 1) return b[1] != kLinkSync1 ? skip_garbage(d, event) : false;
  if (k < kLinkHeaderSize - 1) return false;
  const uint32_t payload_size = read_u16_le(b + kPayloadSizeOffset);
  if (k == kLinkHeaderSize - 1) {
    if (payload_size <= kLinkMaxPayload) return false;
    if (d->resyncing) return skip_garbage(d, event);
    return reject(d, LinkError::kBadLength, event);
  }
  const uint32_t frame_size = kLinkOverhead + payload_size;
  if (k + 1 < frame_size) return false;
  // k + 1 == frame_size: the whole frame is here.
  const uint32_t crc = crc32_update(0, b, kLinkHeaderSize + payload_size);
  if (crc != read_u32_le(b + kLinkHeaderSize + payload_size)) return reject(d, LinkError::kBadCrc, event);
  d->consume_next = frame_size;
  d->resyncing = false;
  if (b[kVersionOffset] != kLinkProtocolVersion) {
    set_event(event, LinkEventKind::kRejected, LinkError::kBadVersion);
    return true;
  }
  event->kind = LinkEventKind::kFrame;
  event->error = LinkError::kNone;
  event->frame.version = b[kVersionOffset];
  event->frame.type = b[kTypeOffset];
  event->frame.sequence = read_u16_le(b + kSequenceOffset);
  event->frame.payload_size = static_cast<uint16_t>(payload_size);
  event->frame.payload = b + kLinkHeaderSize;
  d->stats.frames += 1;
  return true;
}

}  // namespace

const char* link_error_name(LinkError error) {
  switch (error) {
    case LinkError::kNone: return "none";
    case LinkError::kBadSync: return "bad_sync";
    case LinkError::kBadVersion: return "bad_version";
    case LinkError::kBadLength: return "bad_length";
    case LinkError::kBadCrc: return "bad_crc";
    case LinkError::kUnknownType: return "unknown_type";
    case LinkError::kBadPayload: return "bad_payload";
  }
  return "unknown";
}

bool link_type_known(uint8_t type) {
  switch (static_cast<LinkType>(type)) {
    case LinkType::kHello:
    case LinkType::kArm:
    case LinkType::kDisarm:
    case LinkType::kSensorFrame:
    case LinkType::kImageChunk:
    case LinkType::kStatusRequest:
    case LinkType::kHelloReply:
    case LinkType::kSetpoint:
    case LinkType::kStatus:
    case LinkType::kFault:
      return true;
  }
  return false;
}

void link_decoder_init(LinkDecoder* decoder) { memset(decoder, 0, sizeof *decoder); }

size_t link_decoder_feed(LinkDecoder* d, const uint8_t* bytes, size_t size, LinkEvent* event) {
  if (d->consume_next != 0) {
    // Drop the frame delivered by the previous call (its payload pointer expires now).
    memmove(d->buffer, d->buffer + d->consume_next, d->fill - d->consume_next);
    d->fill -= d->consume_next;
    d->consume_next = 0;
    d->scanned = 0;
  }
  size_t used = 0;
  for (;;) {
    // First finish checking bytes already held (left over after a resync or a frame).
    while (d->scanned < d->fill) {
      if (examine_next(d, event)) return used;
    }
    if (used == size) break;
    // Then take input: the payload and CRC need no per-byte check, so copy them in one go
    // (never beyond the end of the frame being assembled).
    size_t take = 1;
    if (d->fill >= kLinkHeaderSize) {
      const uint32_t frame_size = kLinkOverhead + read_u16_le(d->buffer + kPayloadSizeOffset);
      const size_t missing = frame_size - d->fill;
      take = missing < size - used ? missing : size - used;
    }
    memcpy(d->buffer + d->fill, bytes + used, take);
    d->fill += static_cast<uint32_t>(take);
    d->stats.bytes_in += static_cast<uint32_t>(take);
    used += take;
    // Bytes before the last one of the copy are payload: mark them checked.
    if (take > 1) d->scanned = d->fill - 1;
  }
  set_event(event, LinkEventKind::kNone, LinkError::kNone);
  return used;
}

size_t link_finish_frame(uint8_t* out, size_t capacity, LinkType type, uint16_t sequence,
                         uint32_t payload_size) {
  if (out == nullptr || payload_size > kLinkMaxPayload) return 0;
  const size_t frame_size = kLinkOverhead + payload_size;
  if (capacity < frame_size) return 0;
  out[0] = kLinkSync0;
  out[1] = kLinkSync1;
  out[kVersionOffset] = kLinkProtocolVersion;
  out[kTypeOffset] = static_cast<uint8_t>(type);
  write_u16_le(out + kSequenceOffset, sequence);
  write_u16_le(out + kPayloadSizeOffset, static_cast<uint16_t>(payload_size));
  write_u32_le(out + kLinkHeaderSize + payload_size, crc32_update(0, out, kLinkHeaderSize + payload_size));
  return frame_size;
}

size_t link_encode_frame(uint8_t* out, size_t capacity, LinkType type, uint16_t sequence,
                         const uint8_t* payload, uint32_t payload_size) {
  if (out == nullptr || payload_size > kLinkMaxPayload || capacity < kLinkOverhead + payload_size) return 0;
  if (payload_size != 0) memmove(out + kLinkHeaderSize, payload, payload_size);
  return link_finish_frame(out, capacity, type, sequence, payload_size);
}

}  // namespace gpsplace
