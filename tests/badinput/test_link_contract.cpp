// Bad-input contract of the controller link (link.hpp, controller_app.hpp): a frame with a bad
// CRC, a bad length, an unknown type or garbage between frames is rejected, counted by reason,
// and answered with nothing; the next good frame is still found and answered. A sensor frame
// with a NaN that arrives over the link faults the loop: the reply carries no new setpoint.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <vector>

#include "blob_writer.hpp"
#include "controller_app.hpp"
#include "fuzz_inputs.hpp"
#include "gpsplace/link.hpp"

namespace gpsplace {
namespace {

struct AppBench {
  std::vector<uint8_t> blob = host::write_blob(fuzzinput::small_spec(2, 5, 6, 3, 8));
  alignas(16) uint8_t arena[4096];
  app::ControllerApp app;
  uint32_t now = 0;
  AppBench() { EXPECT_EQ(app::app_init(&app, blob.data(), blob.size(), arena, sizeof arena, 1000), Status::kOk); }
  // Feeds bytes; returns the frames the controller sent back.
  std::vector<LinkFrame> feed(const std::vector<uint8_t>& bytes) {
    replies.clear();
    size_t used = 0;
    while (used < bytes.size()) {
      used += app::app_receive(&app, bytes.data() + used, bytes.size() - used, ++now);
      replies.insert(replies.end(), app::app_output(app), app::app_output(app) + app::app_output_size(app));
      app::app_output_clear(&app);
    }
    std::vector<LinkFrame> frames;
    LinkDecoder d;
    link_decoder_init(&d);
    size_t at = 0;
    for (;;) {
      LinkEvent e;
      at += link_decoder_feed(&d, replies.data() + at, replies.size() - at, &e);
      if (e.kind == LinkEventKind::kNone) break;
      EXPECT_EQ(e.kind, LinkEventKind::kFrame) << "the controller's replies are well-formed";
      if (e.kind == LinkEventKind::kFrame) {
        payloads.emplace_back(e.frame.payload, e.frame.payload + e.frame.payload_size);
        LinkFrame f = e.frame;
        f.payload = payloads.back().data();
        frames.push_back(f);
      }
    }
    return frames;
  }
  LinkCounters counters() const { return app::app_status(app).counters; }
  std::vector<uint8_t> replies;
  std::vector<std::vector<uint8_t>> payloads;
};

std::vector<uint8_t> frame(size_t n, const uint8_t* p) { return std::vector<uint8_t>(p, p + n); }

std::vector<uint8_t> status_request(uint16_t seq) {
  uint8_t b[kLinkMaxFrame];
  return frame(link_write_empty(LinkType::kStatusRequest, seq, b, sizeof b), b);
}

std::vector<uint8_t> arm(uint16_t seq) {
  uint8_t b[kLinkMaxFrame];
  return frame(link_write_arm(LinkArm{0, 1, 0, 0}, seq, b, sizeof b), b);
}

std::vector<uint8_t> sensor(uint16_t seq, uint32_t tick, float q0) {
  LinkSensorFrame s;
  std::memset(&s, 0, sizeof s);
  s.tick = tick;
  s.joints = 6;
  s.frame.q[0] = q0;
  s.frame.flange_rotation[0] = s.frame.flange_rotation[4] = s.frame.flange_rotation[8] = 1.0f;
  uint8_t b[kLinkMaxFrame];
  return frame(link_write_sensor_frame(s, seq, b, sizeof b), b);
}

TEST(LinkContract, BadCrcIsRejectedCountedAndUnanswered) {
  AppBench a;
  std::vector<uint8_t> bad = status_request(1);
  bad.back() ^= 0x01;
  EXPECT_TRUE(a.feed(bad).empty()) << "no reply to a frame with a bad CRC";
  EXPECT_EQ(a.counters().rejected_crc, 1u);
  EXPECT_EQ(a.counters().frames_rejected, 1u);
  EXPECT_EQ(a.counters().frames_ok, 0u);
  // A corrupted payload byte (CRC no longer matches), then a good frame in the same chunk.
  std::vector<uint8_t> stream = arm(2);
  stream[9] ^= 0x80;
  const std::vector<uint8_t> good = status_request(3);
  stream.insert(stream.end(), good.begin(), good.end());
  const std::vector<LinkFrame> replies = a.feed(stream);
  ASSERT_EQ(replies.size(), 1u) << "the frame after a rejected one is still found";
  EXPECT_EQ(replies[0].type, static_cast<uint8_t>(LinkType::kStatus));
  LinkStatus st;
  ASSERT_EQ(link_read_status(replies[0], &st), LinkError::kNone);
  EXPECT_EQ(st.counters.rejected_crc, 2u);
  EXPECT_EQ(st.counters.frames_rejected, 2u);
  EXPECT_EQ(st.loop_state, static_cast<uint8_t>(LoopState::kIdle)) << "the corrupted arm did not arm";
}

TEST(LinkContract, GarbageLengthAndTypeAreCountedByReason) {
  AppBench a;
  EXPECT_TRUE(a.feed({0x00, 0x11, 0x22, 0x33}).empty());
  EXPECT_EQ(a.counters().rejected_sync, 1u);
  // A good frame ends the resynchronisation (during which impossible lengths are skipped
  // silently as chance sync pairs).
  EXPECT_EQ(a.feed(status_request(0)).size(), 1u);
  std::vector<uint8_t> too_long = status_request(1);
  write_u16_le(too_long.data() + 6, kLinkMaxPayload + 1);
  EXPECT_TRUE(a.feed(too_long).empty());
  EXPECT_EQ(a.counters().rejected_length, 1u);
  uint8_t b[kLinkMaxFrame];
  const uint8_t payload[4] = {1, 2, 3, 4};
  const std::vector<uint8_t> unknown = frame(link_encode_frame(b, sizeof b, static_cast<LinkType>(0x42), 2, payload, 4), b);
  EXPECT_TRUE(a.feed(unknown).empty());
  EXPECT_EQ(a.counters().rejected_type, 1u);
  // Wrong payload size for its type (CRC good).
  const std::vector<uint8_t> short_arm = frame(link_encode_frame(b, sizeof b, LinkType::kArm, 3, payload, 4), b);
  EXPECT_TRUE(a.feed(short_arm).empty());
  EXPECT_EQ(a.counters().rejected_length, 2u);
  EXPECT_EQ(a.counters().frames_ok, 1u);
  EXPECT_EQ(a.counters().frames_rejected, 4u);
}

TEST(LinkContract, NanSensorFrameFaultsWithoutSetpoint) {
  AppBench a;
  a.feed(arm(1));
  std::vector<LinkFrame> r = a.feed(sensor(2, 10, 0.1f));
  ASSERT_FALSE(r.empty());
  LinkSetpoint sp;
  ASSERT_EQ(link_read_setpoint(r.back(), &sp), LinkError::kNone);
  EXPECT_TRUE(sp.flags & kLinkSetpointNew);
  const float held = sp.q_cmd[0];
  r = a.feed(sensor(3, 11, std::numeric_limits<float>::quiet_NaN()));
  bool saw_setpoint = false, saw_fault = false;
  for (const LinkFrame& f : r) {
    if (f.type == static_cast<uint8_t>(LinkType::kSetpoint)) {
      saw_setpoint = true;
      ASSERT_EQ(link_read_setpoint(f, &sp), LinkError::kNone);
      EXPECT_FALSE(sp.flags & kLinkSetpointNew) << "a NaN frame never yields a new setpoint";
      EXPECT_EQ(sp.status, static_cast<uint8_t>(Status::kSensorNonFinite));
      EXPECT_EQ(sp.q_cmd[0], held);
    }
    if (f.type == static_cast<uint8_t>(LinkType::kFault)) {
      saw_fault = true;
      LinkFault fault;
      ASSERT_EQ(link_read_fault(f, &fault), LinkError::kNone);
      EXPECT_EQ(fault.reason, static_cast<uint8_t>(Status::kSensorNonFinite));
    }
  }
  EXPECT_TRUE(saw_setpoint);
  EXPECT_TRUE(saw_fault);
  EXPECT_EQ(a.counters().faults, 1u);
}

}  // namespace
}  // namespace gpsplace
