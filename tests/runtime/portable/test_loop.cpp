// build_state, the target loop state machine and the replay hash.
#include <string.h>

#include "cases.hpp"
#include "check.hpp"
#include "fixtures.hpp"
#include "gpsplace/blob.hpp"
#include "gpsplace/loop.hpp"
#include "gpsplace/replay.hpp"
#include "gpsplace/state.hpp"

namespace gpsplace::testing {
namespace {

Fixture g_fixture;
alignas(16) uint8_t g_blob[kFixtureMaxBlobBytes];
alignas(16) uint8_t g_arena_memory[1024];
BlobView g_view;
Loop g_loop;

bool setup() {
  if (!make_fixture(kUr10Dims, 21, &g_fixture)) return false;
  const size_t size = encode_fixture(g_fixture, g_blob, sizeof g_blob);
  return size != 0 && blob_load(g_blob, size, &g_view, nullptr) == Status::kOk;
}

Status boot(const LoopModel& model) {
  Arena arena;
  arena_init(&arena, g_arena_memory, sizeof g_arena_memory);
  return loop_boot(model, &g_loop, &arena);
}

bool same_floats(const float* a, const float* b, uint32_t n) { return memcmp(a, b, 4 * n) == 0; }

}  // namespace

void build_state_matches_double_reference() {
  GP_CHECK(setup());
  Rng rng;
  rng_seed(&rng, 77);
  float x[kMaxStateDim];
  for (int trial = 0; trial < 50; ++trial) {
    SensorFrame f;
    make_frame(&rng, 6, &f);
    build_state(g_view.layout, f, x);
    for (int i = 0; i < 6; ++i) {
      GP_CHECK(x[i] == f.q[i]);
      GP_CHECK(x[6 + i] == f.qd[i]);
    }
    for (uint32_t p = 0; p < 3; ++p) {
      const float* o = g_view.layout.point_offsets + 3 * p;
      double r[3];
      for (int a = 0; a < 3; ++a) {
        r[a] = 0;
        for (int b = 0; b < 3; ++b) r[a] += static_cast<double>(f.flange_rotation[3 * a + b]) * o[b];
      }
      const double* w = nullptr;
      double wd[3] = {f.flange_angular_velocity[0], f.flange_angular_velocity[1], f.flange_angular_velocity[2]};
      w = wd;
      const double cross[3] = {w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]};
      for (int a = 0; a < 3; ++a) {
        GP_CHECK_NEAR(x[12 + 3 * p + a], r[a] + f.flange_position[a], 1e-6);
        GP_CHECK_NEAR(x[21 + 3 * p + a], f.flange_velocity[a] + cross[a], 1e-6);
      }
    }
  }
  // A point at the flange origin moves with the flange; offsets along the rotation axis too.
  SensorFrame f;
  make_frame(&rng, 6, &f);
  for (int e = 0; e < 9; ++e) f.flange_rotation[e] = (e % 4 == 0) ? 1.0f : 0.0f;
  f.flange_angular_velocity[0] = f.flange_angular_velocity[1] = 0.0f;
  f.flange_angular_velocity[2] = 2.0f;
  build_state(g_view.layout, f, x);
  // Point 0 is (0, 0, 0.1): on the z axis, so w x r = 0.
  for (int a = 0; a < 3; ++a) GP_CHECK(x[21 + a] == f.flange_velocity[a]);
  // Point 1 is (0.02, -0.01, 0.1): w x r = (0.02, 0.04, 0).
  GP_CHECK_NEAR(x[24] - f.flange_velocity[0], 0.02, 1e-7);
  GP_CHECK_NEAR(x[25] - f.flange_velocity[1], 0.04, 1e-7);
}

void loop_runs_episode_to_done() {
  GP_CHECK(setup());
  const LoopModel model{&g_view, loop_default_params()};
  GP_CHECK_STATUS(boot(model), Status::kOk);
  GP_CHECK(g_loop.state == LoopState::kIdle);
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 1, 555, true, 0), Status::kOk);
  Rng rng;
  rng_seed(&rng, 3);
  LoopOutput out;
  SensorFrame frame;
  // The loop's output equals a direct executor call with the same seed.
  Rng mirror;
  rng_seed(&mirror, 555);
  float x[30], inc[6], sp[6];
  for (uint32_t t = 0; t < 20; ++t) {
    make_frame(&rng, 6, &frame);
    GP_CHECK_STATUS(loop_step(model, &g_loop, frame, t + 1, &out), Status::kOk);
    GP_CHECK(out.new_setpoint && out.setpoint_valid);
    build_state(g_view.layout, frame, x);
    GP_CHECK_STATUS(tvlg_step(g_view, &g_loop.workspace, 1, t, x, frame.q, &mirror, inc, sp), Status::kOk);
    GP_CHECK(same_floats(out.setpoint, sp, 6) && same_floats(out.increment, inc, 6));
    GP_CHECK(out.state == (t + 1 < 20 ? LoopState::kRunning : LoopState::kDone));
  }
  // Done: no new setpoint, the last one is held.
  LoopOutput held;
  GP_CHECK_STATUS(loop_step(model, &g_loop, frame, 30, &held), Status::kInvalidTransition);
  GP_CHECK(!held.new_setpoint && held.setpoint_valid && same_floats(held.setpoint, out.setpoint, 6));
  // Re-arming from done starts a new episode.
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 0, 1, false, 31), Status::kOk);
  GP_CHECK(g_loop.state == LoopState::kRunning && g_loop.t == 0);
}

// Gains that are finite in the blob but overflow at a real state: the tick is refused, the loop
// faults with kNonFiniteAction and holds the last safe setpoint.
void loop_faults_on_an_action_that_overflows() {
  GP_CHECK(make_fixture(kUr10Dims, 21, &g_fixture));
  const uint32_t dx = 30, du = 6;
  float* gain = g_fixture.steps + tvlg_step_floats(dx, du);  // condition 0, t = 1
  for (uint32_t j = 0; j < 6; ++j) gain[j * du + 2] = (j % 2 == 0 ? 3e38f : -3e38f);  // row 2
  const size_t size = encode_fixture(g_fixture, g_blob, sizeof g_blob);
  GP_CHECK(size != 0);
  GP_CHECK_STATUS(blob_load(g_blob, size, &g_view, nullptr), Status::kOk);
  const LoopModel model{&g_view, loop_default_params()};
  GP_CHECK_STATUS(boot(model), Status::kOk);
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 0, 9, false, 0), Status::kOk);
  SensorFrame frame;
  Rng rng;
  rng_seed(&rng, 8);
  make_frame(&rng, 6, &frame);
  for (uint32_t j = 0; j < 6; ++j) frame.q[j] = (j % 2 == 0 ? 0.9f : -0.9f);  // K_2j q_j = +-Inf
  LoopOutput first, out;
  GP_CHECK_STATUS(loop_step(model, &g_loop, frame, 1, &first), Status::kOk);  // t = 0 is sound
  GP_CHECK_STATUS(loop_step(model, &g_loop, frame, 2, &out), Status::kNonFiniteAction);
  GP_CHECK(out.state == LoopState::kFault && !out.new_setpoint && out.setpoint_valid);
  GP_CHECK(same_floats(out.setpoint, first.setpoint, 6));
  GP_CHECK(g_loop.fault_reason == Status::kNonFiniteAction);
  GP_CHECK_STATUS(loop_step(model, &g_loop, frame, 3, &out), Status::kFaulted);
}

void loop_faults_on_bad_frames_and_holds_setpoint() {
  GP_CHECK(setup());
  const LoopModel model{&g_view, loop_default_params()};
  Rng rng;
  rng_seed(&rng, 4);
  struct Corruption {
    int kind;
    Status expected;
  };
  const Corruption corruptions[] = {
      {0, Status::kSensorNonFinite},       {1, Status::kSensorNonFinite},
      {2, Status::kSensorNonFinite},       {3, Status::kSensorJointOutOfRange},
      {4, Status::kSensorJointOutOfRange}, {5, Status::kSensorVelocityTooHigh},
  };
  for (const Corruption& c : corruptions) {
    GP_CHECK_STATUS(boot(model), Status::kOk);
    GP_CHECK_STATUS(loop_arm(model, &g_loop, 0, 9, true, 0), Status::kOk);
    SensorFrame good;
    make_frame(&rng, 6, &good);
    LoopOutput first, out;
    GP_CHECK_STATUS(loop_step(model, &g_loop, good, 1, &first), Status::kOk);
    SensorFrame bad = good;
    switch (c.kind) {
      case 0: bad.q[2] = __builtin_nanf(""); break;
      case 1: bad.flange_rotation[4] = __builtin_inff(); break;
      case 2: bad.flange_angular_velocity[1] = -__builtin_inff(); break;
      case 3: bad.q[3] = 3.0f + 0.06f; break;   // upper 3 + margin 0.05
      case 4: bad.q[0] = -3.0f - 0.06f; break;
      default: bad.qd[5] = -4.5f; break;        // |qd| > 4 rad/s
    }
    GP_CHECK_STATUS(loop_step(model, &g_loop, bad, 2, &out), c.expected);
    GP_CHECK(out.state == LoopState::kFault && !out.new_setpoint && out.setpoint_valid);
    GP_CHECK(same_floats(out.setpoint, first.setpoint, 6));  // the last safe setpoint
    // Good frames are refused until re-armed; the hold persists.
    GP_CHECK_STATUS(loop_step(model, &g_loop, good, 3, &out), Status::kFaulted);
    GP_CHECK(!out.new_setpoint && same_floats(out.setpoint, first.setpoint, 6));
    GP_CHECK(g_loop.fault_reason == c.expected);
    GP_CHECK_STATUS(loop_arm(model, &g_loop, 0, 9, true, 4), Status::kOk);
    GP_CHECK_STATUS(loop_step(model, &g_loop, good, 5, &out), Status::kOk);
    GP_CHECK(out.new_setpoint);
  }
  // Within the margin is accepted.
  GP_CHECK_STATUS(boot(model), Status::kOk);
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 0, 9, false, 0), Status::kOk);
  SensorFrame edge;
  make_frame(&rng, 6, &edge);
  edge.q[1] = 3.04f;
  edge.qd[2] = 3.9f;
  LoopOutput out;
  GP_CHECK_STATUS(loop_step(model, &g_loop, edge, 1, &out), Status::kOk);
  // Stopping a running episode holds its setpoint and allows re-arming.
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 0, 9, false, 2), Status::kInvalidTransition);
  GP_CHECK_STATUS(loop_stop(model, &g_loop, 2, &out), Status::kOk);
  GP_CHECK(out.state == LoopState::kIdle && out.setpoint_valid && !out.new_setpoint);
  GP_CHECK_STATUS(loop_stop(model, &g_loop, 2, &out), Status::kInvalidTransition);
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 0, 9, false, 2), Status::kOk);
  // A fault before any setpoint: nothing valid to hold.
  GP_CHECK_STATUS(boot(model), Status::kOk);
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 0, 9, false, 0), Status::kOk);
  edge.q[0] = __builtin_nanf("");
  GP_CHECK_STATUS(loop_step(model, &g_loop, edge, 1, &out), Status::kSensorNonFinite);
  GP_CHECK(!out.setpoint_valid && !out.new_setpoint);
}

void loop_watchdog_faults_when_frames_stop() {
  GP_CHECK(setup());
  LoopParams params = loop_default_params();
  params.watchdog_ticks = 3;
  const LoopModel model{&g_view, params};
  GP_CHECK_STATUS(boot(model), Status::kOk);
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 0, 1, false, 100), Status::kOk);
  Rng rng;
  rng_seed(&rng, 5);
  SensorFrame frame;
  make_frame(&rng, 6, &frame);
  LoopOutput out;
  GP_CHECK_STATUS(loop_step(model, &g_loop, frame, 101, &out), Status::kOk);
  GP_CHECK_STATUS(loop_poll(model, &g_loop, 104, &out), Status::kOk);  // 3 ticks: still fine
  GP_CHECK(out.state == LoopState::kRunning);
  GP_CHECK_STATUS(loop_poll(model, &g_loop, 105, &out), Status::kSensorTimeout);
  GP_CHECK(out.state == LoopState::kFault && out.setpoint_valid && !out.new_setpoint);
  GP_CHECK_STATUS(loop_step(model, &g_loop, frame, 106, &out), Status::kFaulted);
  // A late frame (gap > watchdog) faults as well.
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 0, 1, false, 200), Status::kOk);
  GP_CHECK_STATUS(loop_step(model, &g_loop, frame, 210, &out), Status::kSensorTimeout);
}

void loop_rejects_invalid_transitions() {
  GP_CHECK(setup());
  const LoopModel model{&g_view, loop_default_params()};
  memset(&g_loop, 0, sizeof g_loop);  // state kBoot
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 0, 1, false, 0), Status::kInvalidTransition);
  GP_CHECK_STATUS(boot(model), Status::kOk);
  Rng rng;
  rng_seed(&rng, 6);
  SensorFrame frame;
  make_frame(&rng, 6, &frame);
  LoopOutput out;
  GP_CHECK_STATUS(loop_step(model, &g_loop, frame, 1, &out), Status::kInvalidTransition);  // idle
  GP_CHECK(!out.setpoint_valid && !out.new_setpoint);
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 4, 1, false, 0), Status::kConditionOutOfRange);
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 3, 1, false, 0), Status::kOk);
  GP_CHECK_STATUS(loop_arm(model, &g_loop, 3, 1, false, 0), Status::kInvalidTransition);  // running
  Arena tiny;
  uint8_t small[32];
  arena_init(&tiny, small, sizeof small);
  GP_CHECK_STATUS(loop_boot(model, &g_loop, &tiny), Status::kArenaTooSmall);
  GP_CHECK(g_loop.state == LoopState::kBoot);
}

namespace {

alignas(16) uint8_t g_replay[4096];

// Two episodes of 3 frames (noise off, then on), the second with a NaN in its last frame.
size_t make_replay(uint8_t* out, size_t capacity) {
  const uint32_t n = 6, frame_floats = replay_frame_floats(n);
  const size_t size = kReplayHeaderSize + 2 * (kReplayEpisodeHeaderSize + 3 * 4 * frame_floats);
  if (size > capacity) return 0;
  memset(out, 0, size);
  write_u32_le(out, kReplayMagic);
  write_u32_le(out + 4, kReplayVersion);
  write_u32_le(out + 8, static_cast<uint32_t>(size));
  write_u32_le(out + 12, 2);
  write_u32_le(out + 16, n);
  Rng rng;
  rng_seed(&rng, 10);
  size_t cursor = kReplayHeaderSize;
  for (uint32_t e = 0; e < 2; ++e) {
    write_u32_le(out + cursor, e);                    // condition
    write_u32_le(out + cursor + 4, e);                // flags: noise on the second
    write_u32_le(out + cursor + 8, 3);                // frames
    write_u32_le(out + cursor + 16, 1000 + e);        // seed
    cursor += kReplayEpisodeHeaderSize;
    for (uint32_t k = 0; k < 3; ++k) {
      SensorFrame f;
      make_frame(&rng, n, &f);
      if (e == 1 && k == 2) f.qd[0] = __builtin_nanf("");
      float* dst = reinterpret_cast<float*>(out + cursor);
      memcpy(dst, f.q, 4 * n);
      memcpy(dst + n, f.qd, 4 * n);
      memcpy(dst + 2 * n, f.flange_position, 12);
      memcpy(dst + 2 * n + 3, f.flange_rotation, 36);
      memcpy(dst + 2 * n + 12, f.flange_velocity, 12);
      memcpy(dst + 2 * n + 15, f.flange_angular_velocity, 12);
      cursor += 4 * frame_floats;
    }
  }
  return size;
}

}  // namespace

void replay_hash_depends_on_every_output() {
  GP_CHECK(setup());
  const size_t size = make_replay(g_replay, sizeof g_replay);
  GP_CHECK(size != 0);
  Arena arena;
  arena_init(&arena, g_arena_memory, sizeof g_arena_memory);
  ReplayResult a, b;
  GP_CHECK_STATUS(replay_run(g_view, loop_default_params(), g_replay, size, &arena, &a), Status::kOk);
  GP_CHECK(a.frames == 6 && a.new_setpoints == 5 && a.faults == 1);
  arena_init(&arena, g_arena_memory, sizeof g_arena_memory);
  GP_CHECK_STATUS(replay_run(g_view, loop_default_params(), g_replay, size, &arena, &b), Status::kOk);
  GP_CHECK(a.hash == b.hash);  // deterministic
  // Another seed changes the noisy episode, hence the hash.
  write_u32_le(g_replay + kReplayHeaderSize + kReplayEpisodeHeaderSize + 3 * 4 * replay_frame_floats(6) + 16, 1);
  arena_init(&arena, g_arena_memory, sizeof g_arena_memory);
  GP_CHECK_STATUS(replay_run(g_view, loop_default_params(), g_replay, size, &arena, &b), Status::kOk);
  GP_CHECK(a.hash != b.hash);
  // Malformed input is refused.
  g_replay[0] ^= 1;
  arena_init(&arena, g_arena_memory, sizeof g_arena_memory);
  GP_CHECK_STATUS(replay_run(g_view, loop_default_params(), g_replay, size, &arena, &b), Status::kBadMagic);
  g_replay[0] ^= 1;
  arena_init(&arena, g_arena_memory, sizeof g_arena_memory);
  GP_CHECK_STATUS(replay_run(g_view, loop_default_params(), g_replay, size - 4, &arena, &b), Status::kTruncated);
}

}  // namespace gpsplace::testing
