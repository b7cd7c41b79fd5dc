#pragma once
// The controller link: framed messages between a host (the HIL harness, or a real arm's
// supervisor) and the controller firmware over a byte stream (UART, pipe, socket).
//
// Frame, little-endian:
//
//   offset   size  field
//   0        1     sync0            kLinkSync0 (0xA5)
//   1        1     sync1            kLinkSync1 (0x5A)
//   2        1     version          kLinkProtocolVersion
//   3        1     type             LinkType
//   4        2     sequence         u16, per sender, +1 per frame sent (wraps)
//   6        2     payload_size     u16, N <= kLinkMaxPayload
//   8        N     payload          layout per type, below
//   8+N      4     crc32            CRC-32 (crc32.hpp) of bytes [0, 8+N): header and payload
//
// Payloads (u8/u16/u32/u64 little-endian; f32 IEEE-754 binary32, little-endian bit pattern;
// reserved bytes are written 0 and ignored on read). Host → controller types are < 0x80,
// controller → host types >= 0x80.
//
//   kHello 0x01 (4):         u16 protocol_version, u16 software_version
//   kHelloReply 0x81 (20):   u16 protocol_version, u16 firmware_version,
//                            u32 blob_crc (the blob header's CRC-32 field), u32 blob_size
//                            (its total_size), u8 blob_status (Status of blob_load), u8
//                            loop_state (LoopState), u8 joints, u8 reserved, u16 conditions,
//                            u16 horizon — the blob identity the host checks before arming
//   kArm 0x02 (20):          u32 condition, u64 seed, u32 watchdog_ms (most ms between sensor
//                            frames while running; 0 disables), u8 noise (0/1), u8[3] reserved
//   kDisarm 0x03 (0)
//   kSensorFrame 0x04 (8 + 4 (2n + 18)): u32 tick (the host's sample index, echoed in the
//                            setpoint), u8 n joints (1..kMaxJoints), u8[3] reserved, then f32:
//                            q[n] rad, qd[n] rad/s, flange position[3] m, flange rotation[9]
//                            (base <- flange, row-major), linear velocity[3] m/s, angular
//                            velocity[3] rad/s, all in the base frame (state.hpp SensorFrame)
//   kImageChunk 0x05 (20 + D): one chunk of a camera image for the CNN policy: u16 image_id,
//                            u16 chunk_index, u16 chunk_count, u16 width, u16 height, u8
//                            channels, u8 pixel_format (kLinkPixelU8: interleaved 8-bit
//                            channels, row-major), u32 byte_offset of this chunk in the image,
//                            u32 tick (the sensor frame it belongs to), then D >= 1 data bytes;
//                            chunk_index < chunk_count, byte_offset + D <= width*height*channels.
//                            Framing only: the controller counts it as unsupported until the
//                            CNN loop consumes images.
//   kStatusRequest 0x06 (0)
//   kSetpoint 0x84 (12 + 4n): u32 tick (of the sensor frame it answers), u32 step (control
//                            steps done in the episode), u8 n, u8 loop_state, u8 status (Status
//                            of the step), u8 flags (kLinkSetpointNew: computed from this frame;
//                            kLinkSetpointValid: a safe setpoint exists — if clear, hold the
//                            servo where it is), then f32 q_cmd[n] rad (the held one when not
//                            new)
//   kStatus 0x86 (68):       u8 loop_state, u8 fault_reason, u8 last_status, u8 reserved,
//                            u32 × 12 counters in LinkCounters order, u32 work_clock_hz,
//                            u32 work_max_counts, u64 work_total_counts (see LinkStatus)
//   kFault 0x87 (12):        u8 reason (Status), u8 loop_state, u16 reserved, u32 step,
//                            u32 tick_ms (the controller's clock when it faulted)
//
// The decoder is a pure, incremental state machine over bytes: any chunking gives the same
// events, and after garbage or a rejected frame it resynchronises on the next sync pair
// (rescanning the bytes it already holds, so a frame that follows a corrupted one is found).
// A frame is accepted only when its CRC-32 matches; the version is checked after the CRC.
// While resynchronising, candidate headers with an impossible length (sync pairs that occur by
// chance inside a rejected frame's payload) are skipped without a new rejection event.
// Nothing here allocates; the encoder writes into a caller buffer.
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/limits.hpp"
#include "gpsplace/state.hpp"

namespace gpsplace {

constexpr uint8_t kLinkSync0 = 0xA5;
constexpr uint8_t kLinkSync1 = 0x5A;
constexpr uint8_t kLinkProtocolVersion = 1;
constexpr uint32_t kLinkHeaderSize = 8;
constexpr uint32_t kLinkCrcSize = 4;
constexpr uint32_t kLinkOverhead = kLinkHeaderSize + kLinkCrcSize;
constexpr uint32_t kLinkMaxPayload = 1024;
constexpr uint32_t kLinkMaxFrame = kLinkOverhead + kLinkMaxPayload;

enum class LinkType : uint8_t {
  kHello = 0x01,
  kArm = 0x02,
  kDisarm = 0x03,
  kSensorFrame = 0x04,
  kImageChunk = 0x05,
  kStatusRequest = 0x06,
  kHelloReply = 0x81,
  kSetpoint = 0x84,
  kStatus = 0x86,
  kFault = 0x87,
};

// Why bytes or a frame were rejected.
enum class LinkError : uint8_t {
  kNone = 0,
  kBadSync,         // bytes that do not start a frame were skipped (one event per run)
  kBadVersion,      // a frame (CRC good) of another protocol version: skipped whole
  kBadLength,       // payload_size above kLinkMaxPayload, or wrong for the frame's type
  kBadCrc,          // the CRC-32 does not match header + payload
  kUnknownType,     // a valid frame of a type the receiver does not know
  kBadPayload,      // a field out of range (joints, chunk bounds, flags)
};

const char* link_error_name(LinkError error);

// Payload sizes per type (the sensor frame and setpoint depend on the joint count).
constexpr uint32_t kLinkHelloSize = 4;
constexpr uint32_t kLinkHelloReplySize = 20;
constexpr uint32_t kLinkArmSize = 20;
constexpr uint32_t kLinkStatusSize = 68;  // 4 + 12 * 4 + 4 + 4 + 8
constexpr uint32_t kLinkFaultSize = 12;
constexpr uint32_t kLinkImageChunkHeaderSize = 20;
constexpr uint32_t link_sensor_frame_size(uint32_t joints) { return 8 + 4 * (2 * joints + 18); }
constexpr uint32_t link_setpoint_size(uint32_t joints) { return 12 + 4 * joints; }

constexpr uint8_t kLinkSetpointNew = 1u << 0;
constexpr uint8_t kLinkSetpointValid = 1u << 1;
constexpr uint8_t kLinkPixelU8 = 0;

// ---- Messages -------------------------------------------------------------------------------

struct LinkHello {
  uint16_t protocol_version;
  uint16_t software_version;
};

struct LinkHelloReply {
  uint16_t protocol_version;
  uint16_t firmware_version;
  uint32_t blob_crc;     // the CRC-32 field of the loaded blob's header
  uint32_t blob_size;    // its total_size field
  uint8_t blob_status;   // Status of blob_load (kOk: the controller can be armed)
  uint8_t loop_state;    // LoopState
  uint8_t joints;
  uint16_t conditions;
  uint16_t horizon;
};

struct LinkArm {
  uint32_t condition;
  uint64_t seed;
  uint32_t watchdog_ms;
  uint8_t noise;  // 0 or 1
};

struct LinkSensorFrame {
  uint32_t tick;
  uint8_t joints;
  SensorFrame frame;  // entries of q, qd beyond `joints` are not sent (read back as 0)
};

struct LinkImageChunk {
  uint16_t image_id;
  uint16_t chunk_index;
  uint16_t chunk_count;
  uint16_t width;
  uint16_t height;
  uint8_t channels;
  uint8_t pixel_format;
  uint32_t byte_offset;
  uint32_t tick;
  uint32_t data_size;
  const uint8_t* data;  // points into the frame's payload
};

struct LinkSetpoint {
  uint32_t tick;
  uint32_t step;
  uint8_t joints;
  uint8_t loop_state;
  uint8_t status;
  uint8_t flags;
  float q_cmd[kMaxJoints];  // rad
};

// The controller's counters, in their wire order.
struct LinkCounters {
  uint32_t frames_ok;          // valid frames of a known type with a valid payload
  uint32_t frames_rejected;    // rejected_crc + rejected_sync + rejected_length + rejected_type
  uint32_t rejected_crc;
  uint32_t rejected_sync;      // runs of skipped bytes
  uint32_t rejected_length;    // bad payload_size (too long, or wrong for its type)
  uint32_t rejected_type;      // bad version, unknown type or a payload field out of range
  uint32_t frames_unsupported; // valid frames this controller does not act on (images)
  uint32_t duplicates;         // sensor frames repeating the last tick: answered again, not stepped
  uint32_t timeouts;           // watchdog expiries while running
  uint32_t faults;             // entries into the fault state (timeouts included)
  uint32_t setpoints_sent;
  uint32_t control_ticks;      // sensor frames that produced a fresh setpoint
};
constexpr uint32_t kLinkCounterCount = 12;

struct LinkStatus {
  uint8_t loop_state;
  uint8_t fault_reason;  // Status
  uint8_t last_status;   // Status of the last command (arm, disarm, step)
  LinkCounters counters;
  // Processing time of control ticks as the controller measured it on its own clock:
  // work_clock_hz counts per second; the total and the largest per tick, from the first byte
  // of each sensor frame to its setpoint being queued (link decode + loop step + encode).
  uint32_t work_clock_hz;
  uint32_t work_max_counts;
  uint64_t work_total_counts;
};

struct LinkFault {
  uint8_t reason;  // Status
  uint8_t loop_state;
  uint32_t step;
  uint32_t tick_ms;
};

// ---- Frames ---------------------------------------------------------------------------------

// A decoded frame. `payload` points into the decoder's buffer and stays valid until the next
// call of link_decoder_feed.
struct LinkFrame {
  uint8_t version;
  uint8_t type;
  uint16_t sequence;
  uint16_t payload_size;
  const uint8_t* payload;
};

enum class LinkEventKind : uint8_t { kNone, kFrame, kRejected };

struct LinkEvent {
  LinkEventKind kind;
  LinkError error;  // kRejected: why
  LinkFrame frame;  // kFrame
};

struct LinkDecoderStats {
  uint32_t bytes_in;       // bytes fed
  uint32_t bytes_skipped;  // bytes dropped while searching for a sync pair
  uint32_t frames;         // frames delivered (CRC good)
};

struct LinkDecoder {
  uint8_t buffer[kLinkMaxFrame];
  uint32_t fill;           // bytes held
  uint32_t scanned;        // leading bytes of `buffer` already checked
  uint32_t consume_next;   // bytes of the frame delivered last, dropped on the next call
  bool resyncing;          // skipping after garbage or a rejection: no further kBadSync event
  LinkDecoderStats stats;
};

void link_decoder_init(LinkDecoder* decoder);

// Consumes bytes until one event occurs or all `size` bytes are used, and returns how many it
// consumed. event->kind == kNone means every byte was consumed and nothing is pending; after
// any other event call again with the rest (even if empty: a frame may already be buffered):
//
//   size_t used = 0;
//   for (;;) { LinkEvent e; used += link_decoder_feed(d, p + used, n - used, &e);
//              if (e.kind == LinkEventKind::kNone) break; handle(e); }
size_t link_decoder_feed(LinkDecoder* decoder, const uint8_t* bytes, size_t size, LinkEvent* event);

// Writes header and CRC around a payload already placed at out + kLinkHeaderSize and returns
// the frame size (0 if payload_size > kLinkMaxPayload or the frame does not fit `capacity`).
size_t link_finish_frame(uint8_t* out, size_t capacity, LinkType type, uint16_t sequence,
                         uint32_t payload_size);

// Copies `payload` into a frame in `out`; returns the frame size or 0 (too long / no room).
size_t link_encode_frame(uint8_t* out, size_t capacity, LinkType type, uint16_t sequence,
                         const uint8_t* payload, uint32_t payload_size);

// ---- Typed encoders (frame size, or 0 if it does not fit `capacity` or a field is out of
// range) and parsers (kNone, or kBadLength / kBadPayload / kUnknownType) -----------------------

size_t link_write_hello(const LinkHello& m, uint16_t sequence, uint8_t* out, size_t capacity);
size_t link_write_hello_reply(const LinkHelloReply& m, uint16_t sequence, uint8_t* out, size_t capacity);
size_t link_write_arm(const LinkArm& m, uint16_t sequence, uint8_t* out, size_t capacity);
size_t link_write_empty(LinkType type, uint16_t sequence, uint8_t* out, size_t capacity);
size_t link_write_sensor_frame(const LinkSensorFrame& m, uint16_t sequence, uint8_t* out, size_t capacity);
size_t link_write_image_chunk(const LinkImageChunk& m, uint16_t sequence, uint8_t* out, size_t capacity);
size_t link_write_setpoint(const LinkSetpoint& m, uint16_t sequence, uint8_t* out, size_t capacity);
size_t link_write_status(const LinkStatus& m, uint16_t sequence, uint8_t* out, size_t capacity);
size_t link_write_fault(const LinkFault& m, uint16_t sequence, uint8_t* out, size_t capacity);

LinkError link_read_hello(const LinkFrame& f, LinkHello* m);
LinkError link_read_hello_reply(const LinkFrame& f, LinkHelloReply* m);
LinkError link_read_arm(const LinkFrame& f, LinkArm* m);
LinkError link_read_empty(const LinkFrame& f);  // disarm, status request
LinkError link_read_sensor_frame(const LinkFrame& f, LinkSensorFrame* m);
LinkError link_read_image_chunk(const LinkFrame& f, LinkImageChunk* m);
LinkError link_read_setpoint(const LinkFrame& f, LinkSetpoint* m);
LinkError link_read_status(const LinkFrame& f, LinkStatus* m);
LinkError link_read_fault(const LinkFrame& f, LinkFault* m);

// True for the ten LinkType values.
bool link_type_known(uint8_t type);

}  // namespace gpsplace
