#pragma once
// Golden replay: a fixed list of episodes of sensor frames run through the target loop, with a
// 64-bit FNV-1a hash over every output. Host and target run the same code on the same blob and
// the same replay input; equal hashes mean bit-identical executor outputs.
//
// Replay input (little-endian, 4-byte aligned, read in place):
//   header  32 bytes: magic kReplayMagic ("GPSR"), version 1, total_size, episode_count,
//           joints n, 3 reserved u32 = 0
//   per episode 32 bytes: condition, flags (bit 0: noise on), frame_count, reserved 0,
//           seed low u32, seed high u32, 2 reserved 0; then frame_count frames of
//           kReplayFrameFloats(n) floats: q (n), qd (n), flange p (3), R (9, row-major),
//           v (3), w (3). Frame k of an episode is given at tick k + 1.
//
// Hashed per frame, in order: the loop state (u32), status (u32), setpoint_valid and
// new_setpoint (u32 each), setpoint (n floats), increment (n floats); and, for frames that
// produced a new setpoint, x (dX), eps (dU) and the unclamped u (dU) from the workspace.
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/blob_view.hpp"
#include "gpsplace/loop.hpp"
#include "gpsplace/status.hpp"

namespace gpsplace {

constexpr uint32_t kReplayMagic = 0x52535047u;  // "GPSR"
constexpr uint32_t kReplayVersion = 1;
constexpr uint32_t kReplayHeaderSize = 32;
constexpr uint32_t kReplayEpisodeHeaderSize = 32;
constexpr uint32_t kReplayFlagNoise = 1u;

constexpr uint32_t replay_frame_floats(uint32_t joints) { return 2 * joints + 18; }

constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ull;
constexpr uint64_t kFnvPrime = 0x100000001b3ull;

inline uint64_t fnv1a_u32(uint64_t hash, uint32_t value) {
  for (int b = 0; b < 4; ++b) {
    hash ^= (value >> (8 * b)) & 0xffu;
    hash *= kFnvPrime;
  }
  return hash;
}

struct ReplayResult {
  uint64_t hash;
  uint32_t frames;      // frames processed
  uint32_t new_setpoints;
  uint32_t faults;      // frames that left the loop in fault
};

// Runs every episode of `input` (capacity bytes available) through a loop booted on `blob`
// with memory from `arena`.
Status replay_run(const BlobView& blob, const LoopParams& params, const uint8_t* input,
                  size_t capacity, Arena* arena, ReplayResult* result);

}  // namespace gpsplace
