// libFuzzer harness: hostile sensor frames into the target control loop. A fixed valid blob
// (n = 6 joints, P = 3 points, M = 2, T = 8) is loaded once; the input is a sequence of raw
// SensorFrame images (little-endian float32 fields, state.hpp order) with one control byte each
// (arm / step / stop / poll, noise on or off). Invariants: a tick either yields a finite
// setpoint within the joint limits, or no new setpoint at all; in fault the loop holds; a frame
// with a NaN or Inf anywhere never produces a setpoint.
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <vector>

#include "blob_writer.hpp"
#include "fuzz_inputs.hpp"
#include "gpsplace/arena.hpp"
#include "gpsplace/loop.hpp"

namespace {

using namespace gpsplace;

#define FUZZ_CHECK(cond, what)                                                     \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      fprintf(stderr, "fuzz_loop_sensor: invariant failed: %s (%s)\n", what, #cond); \
      abort();                                                                     \
    }                                                                              \
  } while (0)

bool finite(float v) { return v == v && v - v == 0.0f; }

struct Fixture {
  std::vector<uint8_t> bytes;
  BlobView view{};
  Fixture() {
    bytes = host::write_blob(fuzzinput::small_spec(2, 8, 6, 3, 99));
    BlobError error;
    if (blob_load(bytes.data(), bytes.size(), &view, &error) != Status::kOk) abort();
  }
};

bool frame_finite(const SensorFrame& f, uint32_t n) {
  for (uint32_t i = 0; i < n; ++i)
    if (!finite(f.q[i]) || !finite(f.qd[i])) return false;
  for (int i = 0; i < 3; ++i)
    if (!finite(f.flange_position[i]) || !finite(f.flange_velocity[i]) ||
        !finite(f.flange_angular_velocity[i]))
      return false;
  for (int i = 0; i < 9; ++i)
    if (!finite(f.flange_rotation[i])) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Fixture fixture;
  const BlobView& v = fixture.view;
  const uint32_t n = v.safety.joints;
  const LoopModel model{&v, loop_default_params()};
  alignas(16) static uint8_t arena_memory[4096];
  Arena arena;
  arena_init(&arena, arena_memory, sizeof arena_memory);
  Loop loop;
  FUZZ_CHECK(loop_boot(model, &loop, &arena) == Status::kOk, "boot");
  FUZZ_CHECK(loop_arm(model, &loop, 0, 1, false, 0) == Status::kOk, "arm");
  constexpr size_t kRecord = 1 + sizeof(SensorFrame);
  uint32_t tick = 1;
  for (size_t at = 0; at + kRecord <= size; at += kRecord, ++tick) {
    const uint8_t control = data[at];
    SensorFrame frame;
    memcpy(&frame, data + at + 1, sizeof frame);
    LoopOutput out;
    const LoopState before = loop.state;
    Status st;
    switch (control & 3) {
      case 0:
        st = loop_arm(model, &loop, (control >> 2) & 1, control, (control >> 3) & 1, tick);
        (void)st;
        continue;
      case 1:
        st = loop_stop(model, &loop, tick, &out);
        FUZZ_CHECK(!out.new_setpoint, "stop yields no new setpoint");
        continue;
      case 2:
        st = loop_poll(model, &loop, tick, &out);
        FUZZ_CHECK(!out.new_setpoint, "poll yields no new setpoint");
        continue;
      default:
        st = loop_step(model, &loop, frame, tick, &out);
        break;
    }
    FUZZ_CHECK(st == out.status, "returned status is out.status");
    if (out.new_setpoint) {
      FUZZ_CHECK(st == Status::kOk && before == LoopState::kRunning, "setpoints only while running");
      FUZZ_CHECK(frame_finite(frame, n), "a non-finite frame never reaches a setpoint");
      for (uint32_t i = 0; i < n; ++i) {
        FUZZ_CHECK(finite(out.setpoint[i]), "setpoint finite");
        FUZZ_CHECK(out.setpoint[i] >= v.safety.lower[i] && out.setpoint[i] <= v.safety.upper[i],
                   "setpoint within the joint limits");
        if (frame.q[i] >= v.safety.lower[i] && frame.q[i] <= v.safety.upper[i]) {
          const float step = out.setpoint[i] - frame.q[i];
          const float bound = v.safety.max_increment[i] * 1.0001f + 1e-6f;
          FUZZ_CHECK(step <= bound && step >= -bound, "increment within max_increment");
        }
      }
    } else {
      FUZZ_CHECK(st != Status::kOk || before != LoopState::kRunning, "a good running tick has a setpoint");
    }
    if (loop.state == LoopState::kFault) {
      FUZZ_CHECK(loop.fault_reason != Status::kOk, "fault has a reason");
    }
  }
  return 0;
}
