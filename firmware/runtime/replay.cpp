// Golden replay (replay.hpp).
#include "gpsplace/replay.hpp"

#include <string.h>

namespace gpsplace {
namespace {

uint32_t bits_of(float v) {
  uint32_t b;
  memcpy(&b, &v, sizeof b);
  return b;
}

uint64_t hash_floats(uint64_t hash, const float* v, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i) hash = fnv1a_u32(hash, bits_of(v[i]));
  return hash;
}

}  // namespace

Status replay_run(const BlobView& blob, const LoopParams& params, const uint8_t* input,
                  size_t capacity, Arena* arena, ReplayResult* result) {
  if (input == nullptr || arena == nullptr || result == nullptr) return Status::kNullArgument;
  memset(result, 0, sizeof *result);
  result->hash = kFnvOffset;
  if (reinterpret_cast<uintptr_t>(input) % 4 != 0) return Status::kMisalignedBuffer;
  if (capacity < kReplayHeaderSize) return Status::kTruncated;
  if (read_u32_le(input) != kReplayMagic) return Status::kBadMagic;
  if (read_u32_le(input + 4) != kReplayVersion) return Status::kUnsupportedVersion;
  const uint32_t total = read_u32_le(input + 8);
  if (total > capacity || total < kReplayHeaderSize) return Status::kTruncated;
  const uint32_t episodes = read_u32_le(input + 12);
  const uint32_t n = read_u32_le(input + 16);
  if (n != blob.safety.joints) return Status::kJointCountMismatch;
  const uint32_t frame_bytes = 4 * replay_frame_floats(n);

  LoopModel model{&blob, params};
  Loop loop;
  Status st = loop_boot(model, &loop, arena);
  if (st != Status::kOk) return st;

  uint64_t hash = kFnvOffset;
  uint32_t cursor = kReplayHeaderSize;
  for (uint32_t e = 0; e < episodes; ++e) {
    if (total - cursor < kReplayEpisodeHeaderSize) return Status::kTruncated;
    const uint8_t* eh = input + cursor;
    const uint32_t condition = read_u32_le(eh), flags = read_u32_le(eh + 4);
    const uint32_t frames = read_u32_le(eh + 8);
    const uint64_t seed = static_cast<uint64_t>(read_u32_le(eh + 16)) |
                          (static_cast<uint64_t>(read_u32_le(eh + 20)) << 32);
    cursor += kReplayEpisodeHeaderSize;
    if (frames > (total - cursor) / frame_bytes) return Status::kTruncated;
    if (loop.state == LoopState::kRunning) {
      LoopOutput stopped;
      loop_stop(model, &loop, 0, &stopped);
    }
    st = loop_arm(model, &loop, condition, seed, (flags & kReplayFlagNoise) != 0, 0);
    if (st != Status::kOk) return st;
    for (uint32_t k = 0; k < frames; ++k) {
      const float* f = reinterpret_cast<const float*>(input + cursor);
      cursor += frame_bytes;
      SensorFrame frame;
      memset(&frame, 0, sizeof frame);
      memcpy(frame.q, f, 4 * n);
      memcpy(frame.qd, f + n, 4 * n);
      memcpy(frame.flange_position, f + 2 * n, 12);
      memcpy(frame.flange_rotation, f + 2 * n + 3, 36);
      memcpy(frame.flange_velocity, f + 2 * n + 12, 12);
      memcpy(frame.flange_angular_velocity, f + 2 * n + 15, 12);
      LoopOutput out;
      loop_step(model, &loop, frame, k + 1, &out);
      hash = fnv1a_u32(hash, static_cast<uint32_t>(out.state));
      hash = fnv1a_u32(hash, static_cast<uint32_t>(out.status));
      hash = fnv1a_u32(hash, out.setpoint_valid ? 1u : 0u);
      hash = fnv1a_u32(hash, out.new_setpoint ? 1u : 0u);
      hash = hash_floats(hash, out.setpoint, n);
      hash = hash_floats(hash, out.increment, n);
      if (out.new_setpoint) {
        const TvlgWorkspace& ws = loop.workspace;
        hash = hash_floats(hash, ws.x, ws.state_dim);
        hash = hash_floats(hash, ws.eps, ws.action_dim);
        hash = hash_floats(hash, ws.u, ws.action_dim);
        result->new_setpoints += 1;
      }
      if (out.state == LoopState::kFault) result->faults += 1;
      result->frames += 1;
    }
  }
  result->hash = hash;
  return Status::kOk;
}

}  // namespace gpsplace
