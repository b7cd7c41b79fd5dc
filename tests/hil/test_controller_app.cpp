// The controller application core in-process: hello identity, arming, setpoints equal to the
// target loop's, duplicate ticks, NaN frames, the watchdog, rejected frames, an invalid blob,
// and output back-pressure.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "controller_app.hpp"
#include "gpsplace/blob.hpp"
#include "gpsplace/link.hpp"
#include "gpsplace/loop.hpp"
#include "link_test_util.hpp"
#include "portable/fixtures.hpp"

namespace gpsplace {
namespace {

using testing_util::Decoded;

class ControllerAppTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(testing::make_fixture(testing::kUr10Dims, 11, &fixture_));
    blob_size_ = testing::encode_fixture(fixture_, blob_, sizeof blob_);
    ASSERT_GT(blob_size_, 0u);
    ASSERT_EQ(app::app_init(&app_, blob_, blob_size_, arena_, sizeof arena_, 1000000), Status::kOk);
  }

  // Sends bytes at time `now` and returns the decoded replies.
  std::vector<Decoded> exchange(const std::vector<uint8_t>& bytes, uint32_t now) {
    std::vector<uint8_t> out;
    size_t used = 0;
    do {
      used += app::app_receive(&app_, bytes.data() + used, bytes.size() - used, now);
      out.insert(out.end(), app::app_output(app_), app::app_output(app_) + app::app_output_size(app_));
      app::app_output_clear(&app_);
    } while (used < bytes.size());
    return testing_util::decode_all(out, out.size() + 1);
  }

  std::vector<Decoded> poll(uint32_t now) {
    app::app_poll(&app_, now);
    std::vector<uint8_t> out(app::app_output(app_), app::app_output(app_) + app::app_output_size(app_));
    app::app_output_clear(&app_);
    return testing_util::decode_all(out, out.size() + 1);
  }

  template <typename Write>
  std::vector<uint8_t> frame(Write write) {
    std::vector<uint8_t> buf(kLinkMaxFrame);
    buf.resize(write(buf.data(), buf.size()));
    return buf;
  }

  std::vector<uint8_t> arm(uint32_t condition, uint64_t seed, uint32_t watchdog_ms, bool noise) {
    const LinkArm m{condition, seed, watchdog_ms, static_cast<uint8_t>(noise)};
    return frame([&](uint8_t* p, size_t c) { return link_write_arm(m, seq_++, p, c); });
  }

  std::vector<uint8_t> sensor(uint32_t tick, const SensorFrame& f) {
    LinkSensorFrame m{};
    m.tick = tick;
    m.joints = 6;
    m.frame = f;
    return frame([&](uint8_t* p, size_t c) { return link_write_sensor_frame(m, seq_++, p, c); });
  }

  LinkStatus status_of(const Decoded& d) {
    LinkStatus s{};
    EXPECT_EQ(link_read_status(d.view(), &s), LinkError::kNone);
    return s;
  }

  LinkSetpoint setpoint_of(const Decoded& d) {
    LinkSetpoint s{};
    EXPECT_EQ(link_read_setpoint(d.view(), &s), LinkError::kNone);
    return s;
  }

  testing::Fixture fixture_;
  alignas(16) uint8_t blob_[testing::kFixtureMaxBlobBytes];
  size_t blob_size_ = 0;
  alignas(16) uint8_t arena_[4096];
  app::ControllerApp app_;
  uint16_t seq_ = 0;
};

TEST_F(ControllerAppTest, HelloRepliesWithTheBlobIdentity) {
  const auto replies = exchange(frame([&](uint8_t* p, size_t c) { return link_write_hello(LinkHello{1, 1}, 0, p, c); }), 0);
  ASSERT_EQ(replies.size(), 1u);
  LinkHelloReply r;
  ASSERT_EQ(link_read_hello_reply(replies[0].view(), &r), LinkError::kNone);
  EXPECT_EQ(r.blob_crc, read_u32_le(blob_ + header_offset::kCrc));
  EXPECT_EQ(r.blob_size, blob_size_);
  EXPECT_EQ(r.blob_status, static_cast<uint8_t>(Status::kOk));
  EXPECT_EQ(r.firmware_version, app::kFirmwareVersion);
  EXPECT_EQ(r.joints, 6);
  EXPECT_EQ(r.conditions, 4);
  EXPECT_EQ(r.horizon, 20);
  EXPECT_EQ(r.loop_state, static_cast<uint8_t>(LoopState::kIdle));
}

TEST_F(ControllerAppTest, SetpointsAreTheTargetLoopsBitForBit) {
  // The reference: the same loop driven directly.
  alignas(16) static uint8_t ref_arena[4096];
  Arena arena;
  arena_init(&arena, ref_arena, sizeof ref_arena);
  BlobView view;
  ASSERT_EQ(blob_load(blob_, blob_size_, &view, nullptr), Status::kOk);
  const LoopModel model{&view, loop_default_params()};
  Loop loop;
  ASSERT_EQ(loop_boot(model, &loop, &arena), Status::kOk);
  ASSERT_EQ(loop_arm(model, &loop, 2, 1234, true, 0), Status::kOk);

  auto replies = exchange(arm(2, 1234, 0, true), 0);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(status_of(replies[0]).last_status, static_cast<uint8_t>(Status::kOk));
  Rng frames;
  rng_seed(&frames, 8);
  for (uint32_t t = 0; t < 20; ++t) {
    SensorFrame f;
    testing::make_frame(&frames, 6, &f);
    LoopOutput want;
    ASSERT_EQ(loop_step(model, &loop, f, t, &want), Status::kOk);
    replies = exchange(sensor(100 + t, f), t);
    ASSERT_EQ(replies.size(), 1u);
    const LinkSetpoint sp = setpoint_of(replies[0]);
    EXPECT_EQ(sp.tick, 100 + t);
    EXPECT_EQ(sp.step, t + 1);
    EXPECT_EQ(sp.flags, kLinkSetpointNew | kLinkSetpointValid);
    EXPECT_EQ(0, std::memcmp(sp.q_cmd, want.setpoint, 6 * sizeof(float))) << "step " << t;
  }
  EXPECT_EQ(app_.loop.state, LoopState::kDone);
  EXPECT_EQ(app_.counters.control_ticks, 20u);
  EXPECT_EQ(app_.counters.setpoints_sent, 20u);
}

TEST_F(ControllerAppTest, ARepeatedTickIsAnsweredAgainWithoutStepping) {
  exchange(arm(0, 1, 0, false), 0);
  Rng frames;
  rng_seed(&frames, 8);
  SensorFrame f;
  testing::make_frame(&frames, 6, &f);
  const auto first = exchange(sensor(0, f), 1);
  const auto again = exchange(sensor(0, f), 2);
  ASSERT_EQ(first.size(), 1u);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(first[0].payload, again[0].payload);
  EXPECT_EQ(app_.loop.t, 1u);
  EXPECT_EQ(app_.counters.duplicates, 1u);
}

TEST_F(ControllerAppTest, ANanFrameFaultsAndHoldsTheLastSafeSetpoint) {
  exchange(arm(1, 1, 0, false), 0);
  Rng frames;
  rng_seed(&frames, 8);
  SensorFrame f;
  testing::make_frame(&frames, 6, &f);
  const LinkSetpoint safe = setpoint_of(exchange(sensor(0, f), 1)[0]);
  f.qd[3] = std::nanf("");
  const auto replies = exchange(sensor(1, f), 2);
  ASSERT_EQ(replies.size(), 2u);  // the fault, then the held setpoint
  LinkFault fault;
  ASSERT_EQ(link_read_fault(replies[0].view(), &fault), LinkError::kNone);
  EXPECT_EQ(fault.reason, static_cast<uint8_t>(Status::kSensorNonFinite));
  const LinkSetpoint held = setpoint_of(replies[1]);
  EXPECT_EQ(held.flags, kLinkSetpointValid);  // not new
  EXPECT_EQ(held.loop_state, static_cast<uint8_t>(LoopState::kFault));
  EXPECT_EQ(0, std::memcmp(held.q_cmd, safe.q_cmd, sizeof held.q_cmd));
  // Later good frames are answered with the held setpoint, never a new one.
  testing::make_frame(&frames, 6, &f);
  const LinkSetpoint later = setpoint_of(exchange(sensor(2, f), 3)[0]);
  EXPECT_EQ(later.status, static_cast<uint8_t>(Status::kFaulted));
  EXPECT_EQ(0, std::memcmp(later.q_cmd, safe.q_cmd, sizeof later.q_cmd));
  EXPECT_EQ(app_.counters.faults, 1u);
  EXPECT_EQ(app_.counters.timeouts, 0u);
}

TEST_F(ControllerAppTest, TheWatchdogFaultsOnMissingFrames) {
  exchange(arm(0, 1, 50, false), 1000);
  Rng frames;
  rng_seed(&frames, 8);
  SensorFrame f;
  testing::make_frame(&frames, 6, &f);
  exchange(sensor(0, f), 1040);
  EXPECT_TRUE(poll(1090).empty());  // exactly 50 ms: still fine
  const auto replies = poll(1091);
  ASSERT_EQ(replies.size(), 1u);
  LinkFault fault;
  ASSERT_EQ(link_read_fault(replies[0].view(), &fault), LinkError::kNone);
  EXPECT_EQ(fault.reason, static_cast<uint8_t>(Status::kSensorTimeout));
  EXPECT_EQ(fault.tick_ms, 1091u);
  EXPECT_TRUE(poll(1200).empty());  // one fault message per entry
  EXPECT_EQ(app_.counters.timeouts, 1u);
  EXPECT_EQ(app_.counters.faults, 1u);
  EXPECT_EQ(app_.loop.state, LoopState::kFault);
  // Re-arming recovers.
  const auto rearmed = exchange(arm(0, 1, 50, false), 1300);
  EXPECT_EQ(status_of(rearmed[0]).loop_state, static_cast<uint8_t>(LoopState::kRunning));
}

TEST_F(ControllerAppTest, CorruptedAndUnknownFramesAreCountedNotActedOn) {
  exchange(arm(0, 1, 0, false), 0);
  Rng frames;
  rng_seed(&frames, 8);
  SensorFrame f;
  testing::make_frame(&frames, 6, &f);
  std::vector<uint8_t> bad = sensor(0, f);
  bad[40] ^= 0x10;
  EXPECT_TRUE(exchange(bad, 1).empty());
  // A controller → host type sent to the controller, with a good CRC.
  std::vector<uint8_t> odd = frame([&](uint8_t* p, size_t c) { return link_write_fault(LinkFault{1, 1, 1, 1}, 0, p, c); });
  EXPECT_TRUE(exchange(odd, 2).empty());
  // A sensor frame for a 5-joint arm.
  LinkSensorFrame five{};
  five.joints = 5;
  five.frame = f;
  EXPECT_TRUE(exchange(frame([&](uint8_t* p, size_t c) { return link_write_sensor_frame(five, 0, p, c); }), 3).empty());
  EXPECT_EQ(app_.counters.rejected_crc, 1u);
  EXPECT_EQ(app_.counters.rejected_type, 2u);
  EXPECT_EQ(app_.counters.frames_rejected, 3u);
  EXPECT_EQ(app_.loop.t, 0u);
  // The next good frame steps normally.
  EXPECT_EQ(setpoint_of(exchange(sensor(0, f), 4)[0]).flags, kLinkSetpointNew | kLinkSetpointValid);
}

TEST_F(ControllerAppTest, AnInvalidBlobAnswersHelloButRefusesToArm) {
  blob_[200] ^= 1;  // breaks the CRC
  ASSERT_EQ(app::app_init(&app_, blob_, blob_size_, arena_, sizeof arena_, 1000), Status::kBadCrc);
  auto replies = exchange(frame([&](uint8_t* p, size_t c) { return link_write_hello(LinkHello{1, 1}, 0, p, c); }), 0);
  ASSERT_EQ(replies.size(), 1u);
  LinkHelloReply r;
  ASSERT_EQ(link_read_hello_reply(replies[0].view(), &r), LinkError::kNone);
  EXPECT_EQ(r.blob_status, static_cast<uint8_t>(Status::kBadCrc));
  EXPECT_EQ(r.blob_size, blob_size_);
  replies = exchange(arm(0, 1, 0, false), 1);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(status_of(replies[0]).last_status, static_cast<uint8_t>(Status::kBadCrc));
}

TEST_F(ControllerAppTest, ManyRequestsInOneChunkAreAllAnswered) {
  std::vector<uint8_t> bytes;
  for (int i = 0; i < 40; ++i) {
    const auto f = frame([&](uint8_t* p, size_t c) { return link_write_empty(LinkType::kStatusRequest, seq_++, p, c); });
    bytes.insert(bytes.end(), f.begin(), f.end());
  }
  // 40 replies of 80 bytes do not fit the 512-byte queue at once: app_receive takes what it
  // can answer and the rest on the next calls.
  const size_t first = app::app_receive(&app_, bytes.data(), bytes.size(), 0);
  EXPECT_LT(first, bytes.size());
  app::app_output_clear(&app_);
  size_t used = first;
  int calls = 1;
  while (used < bytes.size()) {
    used += app::app_receive(&app_, bytes.data() + used, bytes.size() - used, 0);
    app::app_output_clear(&app_);
    ++calls;
  }
  EXPECT_GT(calls, 1);
  EXPECT_EQ(app_.counters.frames_ok, 40u);
}

TEST_F(ControllerAppTest, WorkIsBookedToTheTickThatCompletes) {
  exchange(arm(0, 1, 0, false), 0);
  app::app_account_work(&app_, 1000);  // the call that armed: not part of any control tick
  Rng frames;
  rng_seed(&frames, 8);
  SensorFrame f;
  testing::make_frame(&frames, 6, &f);
  exchange(sensor(0, f), 1);
  app::app_account_work(&app_, 30);
  EXPECT_EQ(app_.work_total, 30u);
  EXPECT_EQ(app_.work_max, 30u);
  app::app_account_work(&app_, 7);  // decoding the first bytes of the next frame
  exchange(sensor(1, f), 2);
  app::app_account_work(&app_, 3);
  EXPECT_EQ(app_.work_total, 40u);
  EXPECT_EQ(app::app_status(app_).work_max_counts, 30u);
}

}  // namespace
}  // namespace gpsplace
