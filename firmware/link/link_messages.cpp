// Typed payloads of the link messages (layouts in link.hpp).
#include <string.h>

#include "gpsplace/blob.hpp"
#include "gpsplace/link.hpp"

namespace gpsplace {
namespace {

// Little-endian writer/reader over a payload; the callers size-check before use.
struct Writer {
  uint8_t* p;
  void u8(uint8_t v) { *p++ = v; }
  void u16(uint16_t v) { write_u16_le(p, v); p += 2; }
  void u32(uint32_t v) { write_u32_le(p, v); p += 4; }
  void u64(uint64_t v) { u32(static_cast<uint32_t>(v)); u32(static_cast<uint32_t>(v >> 32)); }
  void f32(float v) { uint32_t bits; memcpy(&bits, &v, sizeof bits); u32(bits); }
  void f32s(const float* v, uint32_t n) { for (uint32_t i = 0; i < n; ++i) f32(v[i]); }
  void zeros(uint32_t n) { for (uint32_t i = 0; i < n; ++i) *p++ = 0; }
};

struct Reader {
  const uint8_t* p;
  uint8_t u8() { return *p++; }
  uint16_t u16() { const uint16_t v = read_u16_le(p); p += 2; return v; }
  uint32_t u32() { const uint32_t v = read_u32_le(p); p += 4; return v; }
  uint64_t u64() { const uint64_t lo = u32(); return lo | (static_cast<uint64_t>(u32()) << 32); }
  float f32() { const uint32_t bits = u32(); float v; memcpy(&v, &bits, sizeof v); return v; }
  void f32s(float* v, uint32_t n) { for (uint32_t i = 0; i < n; ++i) v[i] = f32(); }
  void skip(uint32_t n) { p += n; }
};

// Room for a payload of `payload_size` bytes in `out`: the writer, or null when it cannot fit.
uint8_t* payload_area(uint8_t* out, size_t capacity, uint32_t payload_size) {
  if (out == nullptr || payload_size > kLinkMaxPayload || capacity < kLinkOverhead + payload_size) return nullptr;
  return out + kLinkHeaderSize;
}

LinkError expect(const LinkFrame& f, LinkType type, uint32_t size) {
  if (f.type != static_cast<uint8_t>(type)) return LinkError::kUnknownType;
  if (f.payload_size != size) return LinkError::kBadLength;
  return LinkError::kNone;
}

void counters_to_array(const LinkCounters& c, uint32_t* a) {
  const uint32_t values[kLinkCounterCount] = {
      c.frames_ok, c.frames_rejected, c.rejected_crc, c.rejected_sync, c.rejected_length,
      c.rejected_type, c.frames_unsupported, c.duplicates, c.timeouts, c.faults,
      c.setpoints_sent, c.control_ticks};
  for (uint32_t i = 0; i < kLinkCounterCount; ++i) a[i] = values[i];
}

void counters_from_array(const uint32_t* a, LinkCounters* c) {
  c->frames_ok = a[0];
  c->frames_rejected = a[1];
  c->rejected_crc = a[2];
  c->rejected_sync = a[3];
  c->rejected_length = a[4];
  c->rejected_type = a[5];
  c->frames_unsupported = a[6];
  c->duplicates = a[7];
  c->timeouts = a[8];
  c->faults = a[9];
  c->setpoints_sent = a[10];
  c->control_ticks = a[11];
}

}  // namespace

size_t link_write_hello(const LinkHello& m, uint16_t sequence, uint8_t* out, size_t capacity) {
  uint8_t* p = payload_area(out, capacity, kLinkHelloSize);
  if (p == nullptr) return 0;
  Writer w{p};
  w.u16(m.protocol_version);
  w.u16(m.software_version);
  return link_finish_frame(out, capacity, LinkType::kHello, sequence, kLinkHelloSize);
}

LinkError link_read_hello(const LinkFrame& f, LinkHello* m) {
  const LinkError e = expect(f, LinkType::kHello, kLinkHelloSize);
  if (e != LinkError::kNone) return e;
  Reader r{f.payload};
  m->protocol_version = r.u16();
  m->software_version = r.u16();
  return LinkError::kNone;
}

size_t link_write_hello_reply(const LinkHelloReply& m, uint16_t sequence, uint8_t* out, size_t capacity) {
  uint8_t* p = payload_area(out, capacity, kLinkHelloReplySize);
  if (p == nullptr) return 0;
  Writer w{p};
  w.u16(m.protocol_version);
  w.u16(m.firmware_version);
  w.u32(m.blob_crc);
  w.u32(m.blob_size);
  w.u8(m.blob_status);
  w.u8(m.loop_state);
  w.u8(m.joints);
  w.zeros(1);
  w.u16(m.conditions);
  w.u16(m.horizon);
  return link_finish_frame(out, capacity, LinkType::kHelloReply, sequence, kLinkHelloReplySize);
}

LinkError link_read_hello_reply(const LinkFrame& f, LinkHelloReply* m) {
  const LinkError e = expect(f, LinkType::kHelloReply, kLinkHelloReplySize);
  if (e != LinkError::kNone) return e;
  Reader r{f.payload};
  m->protocol_version = r.u16();
  m->firmware_version = r.u16();
  m->blob_crc = r.u32();
  m->blob_size = r.u32();
  m->blob_status = r.u8();
  m->loop_state = r.u8();
  m->joints = r.u8();
  r.skip(1);
  m->conditions = r.u16();
  m->horizon = r.u16();
  return LinkError::kNone;
}

size_t link_write_arm(const LinkArm& m, uint16_t sequence, uint8_t* out, size_t capacity) {
  uint8_t* p = payload_area(out, capacity, kLinkArmSize);
  if (p == nullptr || m.noise > 1) return 0;
  Writer w{p};
  w.u32(m.condition);
  w.u64(m.seed);
  w.u32(m.watchdog_ms);
  w.u8(m.noise);
  w.zeros(3);
  return link_finish_frame(out, capacity, LinkType::kArm, sequence, kLinkArmSize);
}

LinkError link_read_arm(const LinkFrame& f, LinkArm* m) {
  const LinkError e = expect(f, LinkType::kArm, kLinkArmSize);
  if (e != LinkError::kNone) return e;
  Reader r{f.payload};
  m->condition = r.u32();
  m->seed = r.u64();
  m->watchdog_ms = r.u32();
  m->noise = r.u8();
  return m->noise > 1 ? LinkError::kBadPayload : LinkError::kNone;
}

size_t link_write_empty(LinkType type, uint16_t sequence, uint8_t* out, size_t capacity) {
  if (type != LinkType::kDisarm && type != LinkType::kStatusRequest) return 0;
  return link_finish_frame(out, capacity, type, sequence, 0);
}

LinkError link_read_empty(const LinkFrame& f) {
  if (f.type != static_cast<uint8_t>(LinkType::kDisarm) &&
      f.type != static_cast<uint8_t>(LinkType::kStatusRequest)) {
    return LinkError::kUnknownType;
  }
  return f.payload_size == 0 ? LinkError::kNone : LinkError::kBadLength;
}

size_t link_write_sensor_frame(const LinkSensorFrame& m, uint16_t sequence, uint8_t* out, size_t capacity) {
  if (m.joints == 0 || m.joints > kMaxJoints) return 0;
  const uint32_t size = link_sensor_frame_size(m.joints);
  uint8_t* p = payload_area(out, capacity, size);
  if (p == nullptr) return 0;
  Writer w{p};
  w.u32(m.tick);
  w.u8(m.joints);
  w.zeros(3);
  const SensorFrame& s = m.frame;
  w.f32s(s.q, m.joints);
  w.f32s(s.qd, m.joints);
  w.f32s(s.flange_position, 3);
  w.f32s(s.flange_rotation, 9);
  w.f32s(s.flange_velocity, 3);
  w.f32s(s.flange_angular_velocity, 3);
  return link_finish_frame(out, capacity, LinkType::kSensorFrame, sequence, size);
}

LinkError link_read_sensor_frame(const LinkFrame& f, LinkSensorFrame* m) {
  if (f.type != static_cast<uint8_t>(LinkType::kSensorFrame)) return LinkError::kUnknownType;
  if (f.payload_size < 8) return LinkError::kBadLength;
  Reader r{f.payload};
  m->tick = r.u32();
  m->joints = r.u8();
  if (m->joints == 0 || m->joints > kMaxJoints) return LinkError::kBadPayload;
  if (f.payload_size != link_sensor_frame_size(m->joints)) return LinkError::kBadLength;
  r.skip(3);
  SensorFrame& s = m->frame;
  memset(&s, 0, sizeof s);
  r.f32s(s.q, m->joints);
  r.f32s(s.qd, m->joints);
  r.f32s(s.flange_position, 3);
  r.f32s(s.flange_rotation, 9);
  r.f32s(s.flange_velocity, 3);
  r.f32s(s.flange_angular_velocity, 3);
  return LinkError::kNone;
}

namespace {

bool image_chunk_fields_ok(const LinkImageChunk& m) {
  if (m.chunk_count == 0 || m.chunk_index >= m.chunk_count) return false;
  if (m.width == 0 || m.height == 0 || m.channels == 0 || m.pixel_format != kLinkPixelU8) return false;
  if (m.data_size == 0) return false;
  const uint64_t image_bytes = static_cast<uint64_t>(m.width) * m.height * m.channels;
  return static_cast<uint64_t>(m.byte_offset) + m.data_size <= image_bytes;
}

}  // namespace

size_t link_write_image_chunk(const LinkImageChunk& m, uint16_t sequence, uint8_t* out, size_t capacity) {
  if (!image_chunk_fields_ok(m) || m.data == nullptr) return 0;
  if (m.data_size > kLinkMaxPayload - kLinkImageChunkHeaderSize) return 0;
  const uint32_t size = kLinkImageChunkHeaderSize + m.data_size;
  uint8_t* p = payload_area(out, capacity, size);
  if (p == nullptr) return 0;
  Writer w{p};
  w.u16(m.image_id);
  w.u16(m.chunk_index);
  w.u16(m.chunk_count);
  w.u16(m.width);
  w.u16(m.height);
  w.u8(m.channels);
  w.u8(m.pixel_format);
  w.u32(m.byte_offset);
  w.u32(m.tick);
  memmove(w.p, m.data, m.data_size);
  return link_finish_frame(out, capacity, LinkType::kImageChunk, sequence, size);
}

LinkError link_read_image_chunk(const LinkFrame& f, LinkImageChunk* m) {
  if (f.type != static_cast<uint8_t>(LinkType::kImageChunk)) return LinkError::kUnknownType;
  if (f.payload_size <= kLinkImageChunkHeaderSize) return LinkError::kBadLength;
  Reader r{f.payload};
  m->image_id = r.u16();
  m->chunk_index = r.u16();
  m->chunk_count = r.u16();
  m->width = r.u16();
  m->height = r.u16();
  m->channels = r.u8();
  m->pixel_format = r.u8();
  m->byte_offset = r.u32();
  m->tick = r.u32();
  m->data_size = f.payload_size - kLinkImageChunkHeaderSize;
  m->data = f.payload + kLinkImageChunkHeaderSize;
  return image_chunk_fields_ok(*m) ? LinkError::kNone : LinkError::kBadPayload;
}

size_t link_write_setpoint(const LinkSetpoint& m, uint16_t sequence, uint8_t* out, size_t capacity) {
  if (m.joints == 0 || m.joints > kMaxJoints) return 0;
  const uint32_t size = link_setpoint_size(m.joints);
  uint8_t* p = payload_area(out, capacity, size);
  if (p == nullptr) return 0;
  Writer w{p};
  w.u32(m.tick);
  w.u32(m.step);
  w.u8(m.joints);
  w.u8(m.loop_state);
  w.u8(m.status);
  w.u8(m.flags);
  w.f32s(m.q_cmd, m.joints);
  return link_finish_frame(out, capacity, LinkType::kSetpoint, sequence, size);
}

LinkError link_read_setpoint(const LinkFrame& f, LinkSetpoint* m) {
  if (f.type != static_cast<uint8_t>(LinkType::kSetpoint)) return LinkError::kUnknownType;
  if (f.payload_size < 12) return LinkError::kBadLength;
  Reader r{f.payload};
  m->tick = r.u32();
  m->step = r.u32();
  m->joints = r.u8();
  if (m->joints == 0 || m->joints > kMaxJoints) return LinkError::kBadPayload;
  if (f.payload_size != link_setpoint_size(m->joints)) return LinkError::kBadLength;
  m->loop_state = r.u8();
  m->status = r.u8();
  m->flags = r.u8();
  if ((m->flags & ~(kLinkSetpointNew | kLinkSetpointValid)) != 0) return LinkError::kBadPayload;
  memset(m->q_cmd, 0, sizeof m->q_cmd);
  r.f32s(m->q_cmd, m->joints);
  return LinkError::kNone;
}

size_t link_write_status(const LinkStatus& m, uint16_t sequence, uint8_t* out, size_t capacity) {
  uint8_t* p = payload_area(out, capacity, kLinkStatusSize);
  if (p == nullptr) return 0;
  Writer w{p};
  w.u8(m.loop_state);
  w.u8(m.fault_reason);
  w.u8(m.last_status);
  w.zeros(1);
  uint32_t counters[kLinkCounterCount];
  counters_to_array(m.counters, counters);
  for (uint32_t c : counters) w.u32(c);
  w.u32(m.work_clock_hz);
  w.u32(m.work_max_counts);
  w.u64(m.work_total_counts);
  return link_finish_frame(out, capacity, LinkType::kStatus, sequence, kLinkStatusSize);
}

LinkError link_read_status(const LinkFrame& f, LinkStatus* m) {
  const LinkError e = expect(f, LinkType::kStatus, kLinkStatusSize);
  if (e != LinkError::kNone) return e;
  Reader r{f.payload};
  m->loop_state = r.u8();
  m->fault_reason = r.u8();
  m->last_status = r.u8();
  r.skip(1);
  uint32_t counters[kLinkCounterCount];
  for (uint32_t& c : counters) c = r.u32();
  counters_from_array(counters, &m->counters);
  m->work_clock_hz = r.u32();
  m->work_max_counts = r.u32();
  m->work_total_counts = r.u64();
  return LinkError::kNone;
}

size_t link_write_fault(const LinkFault& m, uint16_t sequence, uint8_t* out, size_t capacity) {
  uint8_t* p = payload_area(out, capacity, kLinkFaultSize);
  if (p == nullptr) return 0;
  Writer w{p};
  w.u8(m.reason);
  w.u8(m.loop_state);
  w.zeros(2);
  w.u32(m.step);
  w.u32(m.tick_ms);
  return link_finish_frame(out, capacity, LinkType::kFault, sequence, kLinkFaultSize);
}

LinkError link_read_fault(const LinkFrame& f, LinkFault* m) {
  const LinkError e = expect(f, LinkType::kFault, kLinkFaultSize);
  if (e != LinkError::kNone) return e;
  Reader r{f.payload};
  m->reason = r.u8();
  m->loop_state = r.u8();
  r.skip(2);
  m->step = r.u32();
  m->tick_ms = r.u32();
  return LinkError::kNone;
}

}  // namespace gpsplace
