// A bounded, deterministic fuzz loop over the link decoder and the controller application:
// 20000 random buffers — pure noise, and streams of valid frames with random mutations
// (bit flips, byte overwrites, insertions, deletions, truncations) — fed in random chunks.
// The decoder must never crash or read out of bounds (run under ASan/UBSan with
// -DGPSPLACE_SANITIZE=ON) and must never accept a frame whose CRC-32 does not match: every
// accepted frame is byte-identical to one of the unmutated frames that went in (or, rarely, to
// bytes a mutation and the garbage after it happened to make whole again).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

#include "controller_app.hpp"
#include "gpsplace/crc32.hpp"
#include "gpsplace/link.hpp"
#include "gpsplace/rng.hpp"
#include "link_test_util.hpp"
#include "portable/fixtures.hpp"

namespace gpsplace {
namespace {

using testing_util::Decoded;

constexpr int kBuffers = 20000;

uint32_t below(Rng* rng, uint32_t n) { return rng_next_u32(rng) % n; }

// A random valid frame of a random type (payload contents random, sizes as the type needs for
// the fixed-size types, anything up to 300 bytes otherwise).
std::vector<uint8_t> random_frame(Rng* rng) {
  static const LinkType kTypes[] = {LinkType::kHello,        LinkType::kArm,        LinkType::kDisarm,
                                    LinkType::kSensorFrame,  LinkType::kImageChunk, LinkType::kStatusRequest,
                                    LinkType::kHelloReply,   LinkType::kSetpoint,   LinkType::kStatus,
                                    LinkType::kFault};
  const LinkType type = kTypes[below(rng, 10)];
  uint32_t size = below(rng, 300);
  if (type == LinkType::kSensorFrame) size = link_sensor_frame_size(1 + below(rng, kMaxJoints));
  std::vector<uint8_t> frame(kLinkOverhead + size);
  for (uint32_t i = 0; i < size; ++i) frame[kLinkHeaderSize + i] = static_cast<uint8_t>(rng_next_u32(rng));
  if (type == LinkType::kSensorFrame) frame[kLinkHeaderSize + 4] = static_cast<uint8_t>((size - 8) / 4 / 2 - 9);
  const size_t n = link_finish_frame(frame.data(), frame.size(), type, static_cast<uint16_t>(rng_next_u32(rng)), size);
  EXPECT_EQ(n, frame.size());
  return frame;
}

void mutate(std::vector<uint8_t>* bytes, Rng* rng) {
  if (bytes->empty()) return;
  switch (below(rng, 5)) {
    case 0:  // flip one bit
      (*bytes)[below(rng, bytes->size())] ^= static_cast<uint8_t>(1u << below(rng, 8));
      break;
    case 1: {  // overwrite 1..4 bytes with different values
      const uint32_t count = 1 + below(rng, 4);
      for (uint32_t i = 0; i < count; ++i) {
        (*bytes)[below(rng, bytes->size())] ^= static_cast<uint8_t>(1 + below(rng, 255));
      }
      break;
    }
    case 2:  // insert a byte
      bytes->insert(bytes->begin() + below(rng, bytes->size() + 1), static_cast<uint8_t>(rng_next_u32(rng)));
      break;
    case 3:  // delete a byte
      bytes->erase(bytes->begin() + below(rng, bytes->size()));
      break;
    default:  // truncate
      bytes->resize(below(rng, bytes->size()));
      break;
  }
}

TEST(LinkFuzz, DecoderNeverAcceptsAFrameWithAWrongCrc) {
  Rng rng;
  rng_seed(&rng, 20240611);
  uint64_t accepted = 0, rejected = 0, mutated_frames = 0, coincidences = 0;
  for (int b = 0; b < kBuffers; ++b) {
    std::vector<uint8_t> stream;
    std::set<std::vector<uint8_t>> intact;  // frames that went in unmutated
    if (b % 4 == 0) {
      stream.resize(below(&rng, 600));
      for (uint8_t& byte : stream) byte = static_cast<uint8_t>(rng_next_u32(&rng));
      // Noise rich in sync bytes, to exercise candidate headers.
      for (uint8_t& byte : stream) {
        if (below(&rng, 8) == 0) byte = below(&rng, 2) ? kLinkSync0 : kLinkSync1;
      }
    } else {
      const uint32_t frames = 1 + below(&rng, 4);
      for (uint32_t f = 0; f < frames; ++f) {
        std::vector<uint8_t> frame = random_frame(&rng);
        if (below(&rng, 2) == 0) {
          intact.insert(frame);
        } else {
          const std::vector<uint8_t> original = frame;
          mutate(&frame, &rng);
          ++mutated_frames;
          // An insertion at either end leaves the frame itself intact.
          if (std::search(frame.begin(), frame.end(), original.begin(), original.end()) != frame.end()) {
            intact.insert(original);
          }
        }
        if (below(&rng, 3) == 0) stream.push_back(static_cast<uint8_t>(rng_next_u32(&rng)));  // garbage
        stream.insert(stream.end(), frame.begin(), frame.end());
      }
    }
    const std::vector<Decoded> events = testing_util::decode_random_chunks(stream, &rng);
    for (const Decoded& d : events) {
      if (d.kind != LinkEventKind::kFrame) {
        ++rejected;
        continue;
      }
      ++accepted;
      // Rebuild the frame from what the decoder reported and check its CRC and provenance.
      std::vector<uint8_t> frame(kLinkOverhead + d.payload.size());
      std::copy(d.payload.begin(), d.payload.end(), frame.begin() + kLinkHeaderSize);
      ASSERT_EQ(link_finish_frame(frame.data(), frame.size(), static_cast<LinkType>(d.type), d.sequence,
                                  static_cast<uint32_t>(d.payload.size())),
                frame.size());
      ASSERT_EQ(d.stored_crc, crc32_update(0, frame.data(), kLinkHeaderSize + d.payload.size()))
          << "buffer " << b << ": accepted a frame whose CRC does not match";
      if (intact.count(frame) != 1) {
        // Not one of the frames sent intact: then the stream must hold exactly these bytes by
        // coincidence (e.g. a frame truncated by one byte followed by a garbage byte equal to
        // the missing one). Rare, and still a frame whose CRC matches.
        ASSERT_NE(std::search(stream.begin(), stream.end(), frame.begin(), frame.end()), stream.end())
            << "buffer " << b << ": accepted bytes that were never on the wire";
        ++coincidences;
      }
    }
  }
  // The loop exercised both outcomes a lot.
  EXPECT_GT(accepted, 10000u);
  EXPECT_GT(rejected, 10000u);
  EXPECT_GT(mutated_frames, 10000u);
  EXPECT_LT(coincidences, 5u);
}

// The whole controller application on random input: never crashes, never overflows its
// output queue, never steps the loop from anything but a valid sensor frame.
TEST(LinkFuzz, ControllerApplicationSurvivesRandomInput) {
  static testing::Fixture fixture;
  ASSERT_TRUE(testing::make_fixture(testing::kUr10Dims, 5, &fixture));
  alignas(16) static uint8_t blob[testing::kFixtureMaxBlobBytes];
  const size_t blob_size = testing::encode_fixture(fixture, blob, sizeof blob);
  ASSERT_GT(blob_size, 0u);
  alignas(16) static uint8_t arena[4096];
  static app::ControllerApp app;
  ASSERT_EQ(app::app_init(&app, blob, blob_size, arena, sizeof arena, 1000), Status::kOk);
  // Arm it, so that valid-looking sensor frames would step the loop.
  uint8_t buf[kLinkMaxFrame];
  const size_t n = link_write_arm(LinkArm{0, 1, 0, 1}, 0, buf, sizeof buf);
  app::app_receive(&app, buf, n, 0);
  app::app_output_clear(&app);
  ASSERT_EQ(app.loop.state, LoopState::kRunning);
  Rng rng;
  rng_seed(&rng, 99);
  uint32_t now = 0;
  for (int b = 0; b < 2000; ++b) {
    std::vector<uint8_t> stream(below(&rng, 400));
    for (uint8_t& byte : stream) {
      byte = static_cast<uint8_t>(rng_next_u32(&rng));
      if (below(&rng, 10) == 0) byte = kLinkSync0;
    }
    size_t used = 0;
    while (used < stream.size()) {
      used += app::app_receive(&app, stream.data() + used, stream.size() - used, ++now);
      ASSERT_LE(app::app_output_size(app), app::kAppOutputCapacity);
      app::app_output_clear(&app);
    }
  }
  EXPECT_EQ(app.loop.t, 0u);  // random bytes never passed a CRC as a sensor frame
  EXPECT_EQ(app.counters.control_ticks, 0u);
  // Garbage is skipped (one rejection per run of it, not per byte).
  EXPECT_GT(app.decoder.stats.bytes_skipped, 300000u);
  EXPECT_GT(app.counters.frames_rejected, 0u);
}

}  // namespace
}  // namespace gpsplace
