// The controller application core (controller_app.hpp).
#include "controller_app.hpp"

#include <string.h>

#include "gpsplace/blob.hpp"

namespace gpsplace::app {
namespace {

uint8_t u8(Status s) { return static_cast<uint8_t>(s); }
uint8_t u8(LoopState s) { return static_cast<uint8_t>(s); }

bool output_has_room(const ControllerApp& app) {
  return kAppOutputCapacity - app.output_size >= kAppLargestReply;
}

uint8_t* output_tail(ControllerApp* app) { return app->output + app->output_size; }
size_t output_room(const ControllerApp& app) { return kAppOutputCapacity - app.output_size; }

// Every reply is at most kAppLargestReply bytes and output_has_room() was checked before the
// frame that caused it was taken, so the writers below cannot run out of room.
void queue(ControllerApp* app, size_t frame_size) {
  app->output_size += frame_size;
  app->tx_sequence = static_cast<uint16_t>(app->tx_sequence + 1);
}

uint32_t joints(const ControllerApp& app) {
  return app.blob_status == Status::kOk ? app.blob.safety.joints : 0;
}

void send_status(ControllerApp* app) {
  queue(app, link_write_status(app_status(*app), app->tx_sequence, output_tail(app), output_room(*app)));
}

void send_fault(ControllerApp* app, uint32_t now_ms) {
  LinkFault fault;
  fault.reason = u8(app->loop.fault_reason);
  fault.loop_state = u8(app->loop.state);
  fault.step = app->loop.t;
  fault.tick_ms = now_ms;
  queue(app, link_write_fault(fault, app->tx_sequence, output_tail(app), output_room(*app)));
}

void send_setpoint(ControllerApp* app, const LinkSetpoint& reply) {
  queue(app, link_write_setpoint(reply, app->tx_sequence, output_tail(app), output_room(*app)));
  app->counters.setpoints_sent += 1;
}

// Counts a transition into fault (from a step or the watchdog) and tells the host.
void note_fault_entry(ControllerApp* app, LoopState before, uint32_t now_ms) {
  if (before == LoopState::kFault || app->loop.state != LoopState::kFault) return;
  app->counters.faults += 1;
  if (app->loop.fault_reason == Status::kSensorTimeout) app->counters.timeouts += 1;
  send_fault(app, now_ms);
}

void handle_hello(ControllerApp* app) {
  LinkHelloReply reply;
  reply.protocol_version = kLinkProtocolVersion;
  reply.firmware_version = kFirmwareVersion;
  reply.blob_crc = app->blob_crc;
  reply.blob_size = app->blob_size;
  reply.blob_status = u8(app->blob_status);
  reply.loop_state = u8(app->loop.state);
  reply.joints = static_cast<uint8_t>(joints(*app));
  const bool ok = app->blob_status == Status::kOk;
  reply.conditions = static_cast<uint16_t>(ok ? app->blob.tvlg.conditions : 0);
  reply.horizon = static_cast<uint16_t>(ok ? app->blob.tvlg.horizon : 0);
  queue(app, link_write_hello_reply(reply, app->tx_sequence, output_tail(app), output_room(*app)));
}

void handle_arm(ControllerApp* app, const LinkArm& arm, uint32_t now_ms) {
  if (app->blob_status != Status::kOk) {
    app->last_status = app->blob_status;
  } else {
    const LoopParams saved = app->model.params;
    app->model.params.watchdog_ticks = arm.watchdog_ms;
    app->last_status = loop_arm(app->model, &app->loop, arm.condition, arm.seed, arm.noise != 0, now_ms);
    if (app->last_status == Status::kOk) {
      app->answered_any = false;
      app->work_pending = 0;
      app->work_discard = true;
    } else {
      app->model.params = saved;
    }
  }
  send_status(app);
}

void handle_disarm(ControllerApp* app, uint32_t now_ms) {
  if (app->blob_status != Status::kOk) {
    app->last_status = app->blob_status;
  } else {
    LoopOutput out;
    app->last_status = loop_stop(app->model, &app->loop, now_ms, &out);
  }
  send_status(app);
}

// kBadPayload (without touching the loop) when there is no controller or the frame is for an
// arm with another joint count.
LinkError handle_sensor_frame(ControllerApp* app, const LinkSensorFrame& m, uint32_t now_ms) {
  if (app->blob_status != Status::kOk || m.joints != app->blob.safety.joints) return LinkError::kBadPayload;
  if (app->answered_any && m.tick == app->last_reply.tick) {
    app->counters.duplicates += 1;
    send_setpoint(app, app->last_reply);
    return LinkError::kNone;
  }
  const LoopState before = app->loop.state;
  LoopOutput out;
  app->last_status = loop_step(app->model, &app->loop, m.frame, now_ms, &out);
  note_fault_entry(app, before, now_ms);
  LinkSetpoint reply;
  reply.tick = m.tick;
  reply.step = app->loop.t;
  reply.joints = m.joints;
  reply.loop_state = u8(out.state);
  reply.status = u8(out.status);
  reply.flags = static_cast<uint8_t>((out.new_setpoint ? kLinkSetpointNew : 0) |
                                     (out.setpoint_valid ? kLinkSetpointValid : 0));
  memcpy(reply.q_cmd, out.setpoint, sizeof reply.q_cmd);
  app->last_reply = reply;
  app->answered_any = true;
  send_setpoint(app, reply);
  if (out.new_setpoint) {
    app->counters.control_ticks += 1;
    app->tick_completed = true;
  }
  return LinkError::kNone;
}

void count_rejection(ControllerApp* app, LinkError error) {
  app->counters.frames_rejected += 1;
  switch (error) {
    case LinkError::kBadCrc: app->counters.rejected_crc += 1; break;
    case LinkError::kBadSync: app->counters.rejected_sync += 1; break;
    case LinkError::kBadLength: app->counters.rejected_length += 1; break;
    case LinkError::kBadVersion:
    case LinkError::kUnknownType:
    case LinkError::kBadPayload:
    case LinkError::kNone: app->counters.rejected_type += 1; break;
  }
}

// One frame with a good CRC: parse by type and act. A payload that does not parse counts as a
// rejection (its size as a length error, anything else as a type error).
void handle_frame(ControllerApp* app, const LinkFrame& frame, uint32_t now_ms) {
  LinkError error = LinkError::kUnknownType;
  switch (static_cast<LinkType>(frame.type)) {
    case LinkType::kHello: {
      LinkHello m;
      error = link_read_hello(frame, &m);
      if (error == LinkError::kNone) handle_hello(app);
      break;
    }
    case LinkType::kArm: {
      LinkArm m;
      error = link_read_arm(frame, &m);
      if (error == LinkError::kNone) handle_arm(app, m, now_ms);
      break;
    }
    case LinkType::kDisarm:
      error = link_read_empty(frame);
      if (error == LinkError::kNone) handle_disarm(app, now_ms);
      break;
    case LinkType::kStatusRequest:
      error = link_read_empty(frame);
      if (error == LinkError::kNone) send_status(app);
      break;
    case LinkType::kSensorFrame: {
      LinkSensorFrame m;
      error = link_read_sensor_frame(frame, &m);
      if (error == LinkError::kNone) error = handle_sensor_frame(app, m, now_ms);
      break;
    }
    case LinkType::kImageChunk: {
      LinkImageChunk m;
      error = link_read_image_chunk(frame, &m);
      if (error == LinkError::kNone) app->counters.frames_unsupported += 1;
      break;
    }
    case LinkType::kHelloReply:
    case LinkType::kSetpoint:
    case LinkType::kStatus:
    case LinkType::kFault:
      error = LinkError::kUnknownType;  // controller → host messages are not commands
      break;
  }
  if (error == LinkError::kNone) {
    app->counters.frames_ok += 1;
  } else {
    count_rejection(app, error);
  }
}

}  // namespace

Status app_init(ControllerApp* app, const uint8_t* blob_bytes, size_t blob_capacity,
                uint8_t* arena_memory, size_t arena_bytes, uint32_t work_clock_hz) {
  if (app == nullptr) return Status::kNullArgument;
  memset(app, 0, sizeof *app);
  link_decoder_init(&app->decoder);
  app->work_clock_hz = work_clock_hz;
  app->loop.state = LoopState::kBoot;
  if (blob_bytes == nullptr) {
    app->blob_status = Status::kNullArgument;
    return app->blob_status;
  }
  if (blob_capacity >= kBlobHeaderSize) {
    app->blob_crc = read_u32_le(blob_bytes + header_offset::kCrc);
    app->blob_size = read_u32_le(blob_bytes + header_offset::kTotalSize);
  }
  app->blob_status = blob_load(blob_bytes, blob_capacity, &app->blob, nullptr);
  if (app->blob_status != Status::kOk) return app->blob_status;
  app->model.blob = &app->blob;
  app->model.params = loop_default_params();
  if (runtime_arena_bytes(app->blob) > arena_bytes) {
    app->blob_status = Status::kArenaTooSmall;
    return app->blob_status;
  }
  Arena arena;
  arena_init(&arena, arena_memory, arena_bytes);
  app->blob_status = loop_boot(app->model, &app->loop, &arena);
  return app->blob_status;
}

size_t app_receive(ControllerApp* app, const uint8_t* bytes, size_t size, uint32_t now_ms) {
  size_t used = 0;
  while (output_has_room(*app)) {
    LinkEvent event;
    used += link_decoder_feed(&app->decoder, bytes + used, size - used, &event);
    if (event.kind == LinkEventKind::kNone) break;
    if (event.kind == LinkEventKind::kRejected) {
      count_rejection(app, event.error);
    } else {
      handle_frame(app, event.frame, now_ms);
    }
  }
  app_poll(app, now_ms);
  return used;
}

void app_poll(ControllerApp* app, uint32_t now_ms) {
  if (app->blob_status != Status::kOk || !output_has_room(*app)) return;
  const LoopState before = app->loop.state;
  LoopOutput out;
  loop_poll(app->model, &app->loop, now_ms, &out);
  note_fault_entry(app, before, now_ms);
}

void app_account_work(ControllerApp* app, uint32_t counts) {
  if (app->work_discard) {
    app->work_discard = false;
    app->work_pending = 0;
    return;
  }
  app->work_pending += counts;
  if (!app->tick_completed) return;
  app->tick_completed = false;
  app->work_total += app->work_pending;
  if (app->work_pending > app->work_max) {
    app->work_max = app->work_pending > 0xffffffffu ? 0xffffffffu : static_cast<uint32_t>(app->work_pending);
  }
  app->work_pending = 0;
}

LinkStatus app_status(const ControllerApp& app) {
  LinkStatus s;
  memset(&s, 0, sizeof s);
  s.loop_state = u8(app.loop.state);
  s.fault_reason = u8(app.loop.fault_reason);
  s.last_status = u8(app.last_status);
  s.counters = app.counters;
  s.work_clock_hz = app.work_clock_hz;
  s.work_max_counts = app.work_max;
  s.work_total_counts = app.work_total;
  return s;
}

}  // namespace gpsplace::app
