// Link codec: the documented frame layout, round trips of every message type under any
// chunking, resynchronisation after garbage and rejected frames, payload validation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "gpsplace/blob.hpp"
#include "gpsplace/crc32.hpp"
#include "gpsplace/link.hpp"
#include "gpsplace/rng.hpp"
#include "link_test_util.hpp"

namespace gpsplace {
namespace {

using testing_util::decode_all;
using testing_util::Decoded;

TEST(LinkFrame, LayoutMatchesTheDocumentation) {
  const LinkHello hello{0x0102, 0x0304};
  uint8_t out[64];
  const size_t size = link_write_hello(hello, 0xBEEF, out, sizeof out);
  ASSERT_EQ(size, kLinkOverhead + kLinkHelloSize);
  const uint8_t header[] = {0xA5, 0x5A, kLinkProtocolVersion, 0x01, 0xEF, 0xBE, 0x04, 0x00};
  EXPECT_EQ(0, std::memcmp(out, header, sizeof header));
  const uint8_t payload[] = {0x02, 0x01, 0x04, 0x03};
  EXPECT_EQ(0, std::memcmp(out + 8, payload, sizeof payload));
  // CRC-32 over header and payload, little-endian after them.
  EXPECT_EQ(read_u32_le(out + 12), crc32_update(0, out, 12));
}

TEST(LinkFrame, EncoderRefusesSmallBuffersAndLongPayloads) {
  uint8_t out[kLinkMaxFrame + 1];
  const LinkHello hello{1, 1};
  EXPECT_EQ(link_write_hello(hello, 0, out, kLinkOverhead + kLinkHelloSize - 1), 0u);
  EXPECT_EQ(link_encode_frame(out, sizeof out, LinkType::kHello, 0, out, kLinkMaxPayload + 1), 0u);
  EXPECT_EQ(link_encode_frame(out, sizeof out, LinkType::kHello, 0, nullptr, 0), kLinkOverhead);
  LinkSensorFrame s{};
  s.joints = 0;
  EXPECT_EQ(link_write_sensor_frame(s, 0, out, sizeof out), 0u);
  s.joints = kMaxJoints + 1;
  EXPECT_EQ(link_write_sensor_frame(s, 0, out, sizeof out), 0u);
}

LinkSensorFrame sample_sensor_frame(uint32_t joints) {
  Rng rng;
  rng_seed(&rng, 7);
  LinkSensorFrame m{};
  m.tick = 123456;
  m.joints = static_cast<uint8_t>(joints);
  for (uint32_t i = 0; i < joints; ++i) {
    m.frame.q[i] = rng_gaussian(&rng);
    m.frame.qd[i] = rng_gaussian(&rng);
  }
  for (int i = 0; i < 3; ++i) {
    m.frame.flange_position[i] = rng_gaussian(&rng);
    m.frame.flange_velocity[i] = rng_gaussian(&rng);
    m.frame.flange_angular_velocity[i] = rng_gaussian(&rng);
  }
  for (int i = 0; i < 9; ++i) m.frame.flange_rotation[i] = rng_gaussian(&rng);
  m.frame.q[0] = -0.0f;  // sign bits survive
  return m;
}

// Every message type, encoded back to back: the bytes of one stream.
std::vector<uint8_t> all_messages_stream(std::vector<uint8_t>* types) {
  std::vector<uint8_t> stream;
  uint8_t buf[kLinkMaxFrame];
  uint16_t seq = 65534;  // wraps inside the stream
  auto add = [&](size_t n, LinkType type) {
    ASSERT_GT(n, 0u);
    stream.insert(stream.end(), buf, buf + n);
    types->push_back(static_cast<uint8_t>(type));
    ++seq;
  };
  add(link_write_hello(LinkHello{1, 77}, seq, buf, sizeof buf), LinkType::kHello);
  LinkHelloReply hr{1, 2, 0xDEADBEEF, 71488, 0, 1, 6, 4, 20};
  add(link_write_hello_reply(hr, seq, buf, sizeof buf), LinkType::kHelloReply);
  LinkArm arm{3, 0x0123456789ABCDEFull, 250, 1};
  add(link_write_arm(arm, seq, buf, sizeof buf), LinkType::kArm);
  add(link_write_empty(LinkType::kDisarm, seq, buf, sizeof buf), LinkType::kDisarm);
  add(link_write_empty(LinkType::kStatusRequest, seq, buf, sizeof buf), LinkType::kStatusRequest);
  const LinkSensorFrame s = sample_sensor_frame(6);
  add(link_write_sensor_frame(s, seq, buf, sizeof buf), LinkType::kSensorFrame);
  uint8_t pixels[300];
  for (int i = 0; i < 300; ++i) pixels[i] = static_cast<uint8_t>(i * 7);
  LinkImageChunk chunk{9, 2, 5, 20, 10, 3, kLinkPixelU8, 300, 17, 300, pixels};
  add(link_write_image_chunk(chunk, seq, buf, sizeof buf), LinkType::kImageChunk);
  LinkSetpoint sp{};
  sp.tick = 19;
  sp.step = 20;
  sp.joints = 6;
  sp.loop_state = 3;
  sp.status = 0;
  sp.flags = kLinkSetpointNew | kLinkSetpointValid;
  for (int i = 0; i < 6; ++i) sp.q_cmd[i] = 0.25f * static_cast<float>(i) - 1.0f;
  add(link_write_setpoint(sp, seq, buf, sizeof buf), LinkType::kSetpoint);
  LinkStatus st{};
  st.loop_state = 4;
  st.fault_reason = 40;
  st.last_status = 41;
  st.counters = LinkCounters{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  st.work_clock_hz = 25000000;
  st.work_max_counts = 0xFFFFFFF0u;
  st.work_total_counts = 0x1122334455667788ull;
  add(link_write_status(st, seq, buf, sizeof buf), LinkType::kStatus);
  LinkFault f{40, 4, 7, 0xCAFEBABE};
  add(link_write_fault(f, seq, buf, sizeof buf), LinkType::kFault);
  return stream;
}

void expect_fields_round_trip(const std::vector<Decoded>& frames) {
  ASSERT_EQ(frames.size(), 10u);
  LinkHello h;
  ASSERT_EQ(link_read_hello(frames[0].view(), &h), LinkError::kNone);
  EXPECT_EQ(h.protocol_version, 1);
  EXPECT_EQ(h.software_version, 77);
  EXPECT_EQ(frames[0].sequence, 65534);
  EXPECT_EQ(frames[2].sequence, 0);  // wrapped
  LinkHelloReply hr;
  ASSERT_EQ(link_read_hello_reply(frames[1].view(), &hr), LinkError::kNone);
  EXPECT_EQ(hr.firmware_version, 2);
  EXPECT_EQ(hr.blob_crc, 0xDEADBEEFu);
  EXPECT_EQ(hr.blob_size, 71488u);
  EXPECT_EQ(hr.loop_state, 1);
  EXPECT_EQ(hr.joints, 6);
  EXPECT_EQ(hr.conditions, 4);
  EXPECT_EQ(hr.horizon, 20);
  LinkArm arm;
  ASSERT_EQ(link_read_arm(frames[2].view(), &arm), LinkError::kNone);
  EXPECT_EQ(arm.condition, 3u);
  EXPECT_EQ(arm.seed, 0x0123456789ABCDEFull);
  EXPECT_EQ(arm.watchdog_ms, 250u);
  EXPECT_EQ(arm.noise, 1);
  EXPECT_EQ(link_read_empty(frames[3].view()), LinkError::kNone);
  EXPECT_EQ(frames[3].type, static_cast<uint8_t>(LinkType::kDisarm));
  EXPECT_EQ(link_read_empty(frames[4].view()), LinkError::kNone);
  LinkSensorFrame s;
  ASSERT_EQ(link_read_sensor_frame(frames[5].view(), &s), LinkError::kNone);
  const LinkSensorFrame want = sample_sensor_frame(6);
  EXPECT_EQ(s.tick, want.tick);
  EXPECT_EQ(s.joints, want.joints);
  EXPECT_EQ(0, std::memcmp(&s.frame, &want.frame, sizeof s.frame));  // bit for bit
  EXPECT_TRUE(std::signbit(s.frame.q[0]));
  LinkImageChunk c;
  ASSERT_EQ(link_read_image_chunk(frames[6].view(), &c), LinkError::kNone);
  EXPECT_EQ(c.image_id, 9);
  EXPECT_EQ(c.chunk_index, 2);
  EXPECT_EQ(c.chunk_count, 5);
  EXPECT_EQ(c.width, 20);
  EXPECT_EQ(c.height, 10);
  EXPECT_EQ(c.channels, 3);
  EXPECT_EQ(c.byte_offset, 300u);
  EXPECT_EQ(c.tick, 17u);
  ASSERT_EQ(c.data_size, 300u);
  for (int i = 0; i < 300; ++i) ASSERT_EQ(c.data[i], static_cast<uint8_t>(i * 7));
  LinkSetpoint sp;
  ASSERT_EQ(link_read_setpoint(frames[7].view(), &sp), LinkError::kNone);
  EXPECT_EQ(sp.tick, 19u);
  EXPECT_EQ(sp.step, 20u);
  EXPECT_EQ(sp.joints, 6);
  EXPECT_EQ(sp.loop_state, 3);
  EXPECT_EQ(sp.flags, kLinkSetpointNew | kLinkSetpointValid);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(sp.q_cmd[i], 0.25f * static_cast<float>(i) - 1.0f);
  LinkStatus st;
  ASSERT_EQ(link_read_status(frames[8].view(), &st), LinkError::kNone);
  EXPECT_EQ(st.loop_state, 4);
  EXPECT_EQ(st.fault_reason, 40);
  EXPECT_EQ(st.last_status, 41);
  EXPECT_EQ(st.counters.frames_ok, 1u);
  EXPECT_EQ(st.counters.rejected_sync, 4u);
  EXPECT_EQ(st.counters.control_ticks, 12u);
  EXPECT_EQ(st.work_clock_hz, 25000000u);
  EXPECT_EQ(st.work_max_counts, 0xFFFFFFF0u);
  EXPECT_EQ(st.work_total_counts, 0x1122334455667788ull);
  LinkFault f;
  ASSERT_EQ(link_read_fault(frames[9].view(), &f), LinkError::kNone);
  EXPECT_EQ(f.reason, 40);
  EXPECT_EQ(f.loop_state, 4);
  EXPECT_EQ(f.step, 7u);
  EXPECT_EQ(f.tick_ms, 0xCAFEBABEu);
}

TEST(LinkDecoder, RoundTripsEveryMessageTypeWholeAndByteByByte) {
  std::vector<uint8_t> types;
  const std::vector<uint8_t> stream = all_messages_stream(&types);
  for (size_t chunk : {stream.size(), size_t{1}, size_t{2}, size_t{7}, size_t{64}}) {
    SCOPED_TRACE(chunk);
    const std::vector<Decoded> got = decode_all(stream, chunk);
    ASSERT_EQ(got.size(), types.size());
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].kind, LinkEventKind::kFrame);
      EXPECT_EQ(got[i].type, types[i]);
    }
    expect_fields_round_trip(got);
  }
}

TEST(LinkDecoder, RandomChunkingGivesTheSameEvents) {
  std::vector<uint8_t> types;
  std::vector<uint8_t> stream = all_messages_stream(&types);
  // Garbage between frames, and one corrupted copy, so rejections are part of the sequence.
  std::vector<uint8_t> noisy = {0x00, 0xA5, 0x13, 0x5A};
  noisy.insert(noisy.end(), stream.begin(), stream.end());
  std::vector<uint8_t> bad(stream.begin(), stream.begin() + 40);
  bad[20] ^= 0x40;
  noisy.insert(noisy.end(), bad.begin(), bad.end());
  noisy.insert(noisy.end(), stream.begin(), stream.end());
  const std::vector<Decoded> reference = decode_all(noisy, noisy.size());
  Rng rng;
  rng_seed(&rng, 3);
  for (int trial = 0; trial < 50; ++trial) {
    const std::vector<Decoded> got = testing_util::decode_random_chunks(noisy, &rng);
    ASSERT_EQ(got.size(), reference.size());
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].kind, reference[i].kind);
      EXPECT_EQ(got[i].error, reference[i].error);
      EXPECT_EQ(got[i].type, reference[i].type);
      EXPECT_EQ(got[i].payload, reference[i].payload);
    }
  }
}

std::vector<uint8_t> status_request(uint16_t seq) {
  uint8_t buf[kLinkOverhead];
  const size_t n = link_write_empty(LinkType::kStatusRequest, seq, buf, sizeof buf);
  return std::vector<uint8_t>(buf, buf + n);
}

std::vector<uint8_t> sensor_frame_bytes(uint16_t seq) {
  uint8_t buf[kLinkMaxFrame];
  const size_t n = link_write_sensor_frame(sample_sensor_frame(6), seq, buf, sizeof buf);
  return std::vector<uint8_t>(buf, buf + n);
}

TEST(LinkDecoder, ResynchronisesAfterGarbageOnTheNextSync) {
  std::vector<uint8_t> bytes = {0x11, 0x22, 0xA5, 0xA5, 0x00, 0x5A, 0x33};
  const std::vector<uint8_t> good = sensor_frame_bytes(5);
  bytes.insert(bytes.end(), good.begin(), good.end());
  const std::vector<Decoded> got = decode_all(bytes, 1);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].kind, LinkEventKind::kRejected);
  EXPECT_EQ(got[0].error, LinkError::kBadSync);  // one event for the whole run
  EXPECT_EQ(got[1].kind, LinkEventKind::kFrame);
  EXPECT_EQ(got[1].sequence, 5);
}

TEST(LinkDecoder, FindsTheFrameThatFollowsACorruptedOne) {
  const size_t frame_size = sensor_frame_bytes(0).size();
  for (size_t at = 2; at < frame_size; ++at) {
    SCOPED_TRACE(at);
    std::vector<uint8_t> bytes = sensor_frame_bytes(1);
    bytes[at] ^= 0x01;
    const std::vector<uint8_t> good = status_request(2);
    // Corrupting the length may make the decoder wait for more bytes than follow: pad with
    // further good frames so the claimed length is reached.
    for (int i = 0; i < 100; ++i) bytes.insert(bytes.end(), good.begin(), good.end());
    const std::vector<Decoded> got = decode_all(bytes, 3);
    ASSERT_GE(got.size(), 2u);
    EXPECT_EQ(got[0].kind, LinkEventKind::kRejected);
    EXPECT_EQ(got[0].error, LinkError::kBadCrc);  // a corrupted version or length too
    int frames = 0;
    for (const Decoded& d : got) {
      if (d.kind == LinkEventKind::kFrame) {
        EXPECT_EQ(d.type, static_cast<uint8_t>(LinkType::kStatusRequest));
        ++frames;
      }
    }
    // Every good frame after it is found, even those a corrupted length made part of the bad
    // frame: the decoder rescans the bytes it holds.
    EXPECT_EQ(frames, 100);
  }
}

TEST(LinkDecoder, RejectsOversizeLengthAndOtherVersions) {
  std::vector<uint8_t> bytes = {0xA5, 0x5A, 0x01, 0x04, 0x00, 0x00, 0x01, 0x04};  // 1025 bytes
  const std::vector<uint8_t> good = status_request(9);
  bytes.insert(bytes.end(), good.begin(), good.end());
  // A frame of version 2 with a good CRC.
  std::vector<uint8_t> v2 = status_request(10);
  v2[2] = 2;
  write_u32_le(v2.data() + 8, crc32_update(0, v2.data(), 8));
  bytes.insert(bytes.end(), v2.begin(), v2.end());
  bytes.insert(bytes.end(), good.begin(), good.end());
  const std::vector<Decoded> got = decode_all(bytes, 1);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].error, LinkError::kBadLength);
  EXPECT_EQ(got[1].kind, LinkEventKind::kFrame);
  EXPECT_EQ(got[2].error, LinkError::kBadVersion);
  EXPECT_EQ(got[3].kind, LinkEventKind::kFrame);
}

TEST(LinkDecoder, CountsBytes) {
  const std::vector<uint8_t> good = status_request(1);
  std::vector<uint8_t> bytes = {0x00, 0x01};
  bytes.insert(bytes.end(), good.begin(), good.end());
  LinkDecoder d;
  link_decoder_init(&d);
  size_t used = 0;
  for (;;) {
    LinkEvent e;
    used += link_decoder_feed(&d, bytes.data() + used, bytes.size() - used, &e);
    if (e.kind == LinkEventKind::kNone) break;
  }
  EXPECT_EQ(used, bytes.size());
  EXPECT_EQ(d.stats.bytes_in, bytes.size());
  EXPECT_EQ(d.stats.bytes_skipped, 2u);
  EXPECT_EQ(d.stats.frames, 1u);
}

LinkFrame frame_of(LinkType type, const std::vector<uint8_t>& payload) {
  LinkFrame f;
  f.version = kLinkProtocolVersion;
  f.type = static_cast<uint8_t>(type);
  f.sequence = 0;
  f.payload_size = static_cast<uint16_t>(payload.size());
  f.payload = payload.data();
  return f;
}

TEST(LinkMessages, ParsersRejectWrongSizesTypesAndFields) {
  LinkHello h;
  EXPECT_EQ(link_read_hello(frame_of(LinkType::kHello, std::vector<uint8_t>(5)), &h), LinkError::kBadLength);
  EXPECT_EQ(link_read_hello(frame_of(LinkType::kArm, std::vector<uint8_t>(4)), &h), LinkError::kUnknownType);
  LinkArm arm;
  std::vector<uint8_t> arm_payload(kLinkArmSize, 0);
  arm_payload[16] = 2;  // noise flag neither 0 nor 1
  EXPECT_EQ(link_read_arm(frame_of(LinkType::kArm, arm_payload), &arm), LinkError::kBadPayload);
  EXPECT_EQ(link_read_empty(frame_of(LinkType::kDisarm, std::vector<uint8_t>(1))), LinkError::kBadLength);
  LinkSensorFrame s;
  std::vector<uint8_t> sensor(link_sensor_frame_size(6), 0);
  sensor[4] = 0;  // zero joints
  EXPECT_EQ(link_read_sensor_frame(frame_of(LinkType::kSensorFrame, sensor), &s), LinkError::kBadPayload);
  sensor[4] = 5;  // size is for 6
  EXPECT_EQ(link_read_sensor_frame(frame_of(LinkType::kSensorFrame, sensor), &s), LinkError::kBadLength);
  sensor[4] = 6;
  EXPECT_EQ(link_read_sensor_frame(frame_of(LinkType::kSensorFrame, sensor), &s), LinkError::kNone);
  LinkSetpoint sp;
  std::vector<uint8_t> setpoint(link_setpoint_size(6), 0);
  setpoint[8] = 6;
  setpoint[11] = 0x80;  // undefined flag
  EXPECT_EQ(link_read_setpoint(frame_of(LinkType::kSetpoint, setpoint), &sp), LinkError::kBadPayload);
  // An image chunk whose data runs past the image.
  uint8_t pixels[8] = {};
  LinkImageChunk c{1, 0, 1, 2, 2, 1, kLinkPixelU8, 0, 0, 8, pixels};
  uint8_t buf[64];
  EXPECT_EQ(link_write_image_chunk(c, 0, buf, sizeof buf), 0u);
  c.data_size = 4;
  const size_t n = link_write_image_chunk(c, 0, buf, sizeof buf);
  ASSERT_GT(n, 0u);
  std::vector<uint8_t> payload(buf + kLinkHeaderSize, buf + n - kLinkCrcSize);
  write_u32_le(payload.data() + 12, 1);  // byte_offset 1: 1 + 4 > 2*2*1
  LinkImageChunk back;
  EXPECT_EQ(link_read_image_chunk(frame_of(LinkType::kImageChunk, payload), &back), LinkError::kBadPayload);
}

}  // namespace
}  // namespace gpsplace
