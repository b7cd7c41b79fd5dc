// Bad-input contract of the target loop: a sensor frame with a NaN or Inf anywhere, a joint
// beyond its limits (plus margin), a joint speed above the bound, or finite values so large that
// the state built from them is not finite, faults the loop with its own status; that frame never
// yields a setpoint, the last safe setpoint is held, and every later frame is refused
// (kFaulted) until the loop is re-armed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "blob_writer.hpp"
#include "fuzz_inputs.hpp"
#include "gpsplace/arena.hpp"
#include "gpsplace/loop.hpp"

namespace gpsplace {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

struct Bench {
  std::vector<uint8_t> bytes = host::write_blob(fuzzinput::small_spec(1, 10, 6, 3, 5));
  BlobView view{};
  LoopModel model{};
  Loop loop{};
  alignas(16) uint8_t arena_memory[2048];
  Bench() {
    BlobError error{};
    EXPECT_EQ(blob_load(bytes.data(), bytes.size(), &view, &error), Status::kOk);
    model = LoopModel{&view, loop_default_params()};
    Arena arena;
    arena_init(&arena, arena_memory, sizeof arena_memory);
    EXPECT_EQ(loop_boot(model, &loop, &arena), Status::kOk);
    EXPECT_EQ(loop_arm(model, &loop, 0, 1, false, 0), Status::kOk);
  }
};

SensorFrame good_frame() {
  SensorFrame f;
  std::memset(&f, 0, sizeof f);
  for (int i = 0; i < 6; ++i) {
    f.q[i] = 0.1f * i;
    f.qd[i] = 0.2f;
  }
  f.flange_rotation[0] = f.flange_rotation[4] = f.flange_rotation[8] = 1.0f;
  f.flange_position[0] = -0.7f;
  f.flange_position[2] = 0.4f;
  return f;
}

struct Case {
  const char* name;
  std::function<void(SensorFrame*)> corrupt;
  Status want;
};

TEST(SensorContract, BadFramesFaultAndHold) {
  const float upper0 = 3.0f;  // small_spec: joint i limits +-(3 + 0.1 i)
  const std::vector<Case> cases = {
      {"q NaN", [](SensorFrame* f) { f->q[2] = kNaN; }, Status::kSensorNonFinite},
      {"q +Inf", [](SensorFrame* f) { f->q[0] = kInf; }, Status::kSensorNonFinite},
      {"qd -Inf", [](SensorFrame* f) { f->qd[5] = -kInf; }, Status::kSensorNonFinite},
      {"qd NaN", [](SensorFrame* f) { f->qd[1] = kNaN; }, Status::kSensorNonFinite},
      {"flange position NaN", [](SensorFrame* f) { f->flange_position[1] = kNaN; }, Status::kSensorNonFinite},
      {"flange rotation Inf", [](SensorFrame* f) { f->flange_rotation[4] = kInf; }, Status::kSensorNonFinite},
      {"flange velocity NaN", [](SensorFrame* f) { f->flange_velocity[0] = kNaN; }, Status::kSensorNonFinite},
      {"angular velocity Inf", [](SensorFrame* f) { f->flange_angular_velocity[2] = kInf; }, Status::kSensorNonFinite},
      {"finite rotation 3e38 and angular velocity 1e10 (the state overflows)", [](SensorFrame* f) {
         for (float& r : f->flange_rotation) r = 3e38f;
         for (float& w : f->flange_angular_velocity) w = 1e10f;
       }, Status::kSensorNonFinite},
      {"joint above limit + margin", [=](SensorFrame* f) { f->q[0] = upper0 + 0.06f; }, Status::kSensorJointOutOfRange},
      {"joint below limit - margin", [=](SensorFrame* f) { f->q[0] = -upper0 - 0.06f; }, Status::kSensorJointOutOfRange},
      {"joint speed 4.01 rad/s", [](SensorFrame* f) { f->qd[3] = 4.01f; }, Status::kSensorVelocityTooHigh},
      {"joint speed -1e30 rad/s", [](SensorFrame* f) { f->qd[4] = -1e30f; }, Status::kSensorVelocityTooHigh},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Bench b;
    LoopOutput out;
    ASSERT_EQ(loop_step(b.model, &b.loop, good_frame(), 1, &out), Status::kOk);
    ASSERT_TRUE(out.new_setpoint);
    float held[kMaxJoints];
    std::memcpy(held, out.setpoint, sizeof held);
    SensorFrame bad = good_frame();
    c.corrupt(&bad);
    EXPECT_EQ(status_name(loop_step(b.model, &b.loop, bad, 2, &out)), std::string(status_name(c.want)));
    EXPECT_EQ(out.status, c.want);
    EXPECT_EQ(out.state, LoopState::kFault);
    EXPECT_FALSE(out.new_setpoint);
    EXPECT_TRUE(out.setpoint_valid);
    for (int i = 0; i < 6; ++i) {
      EXPECT_EQ(out.setpoint[i], held[i]) << "joint " << i << ": the last safe setpoint is held";
      EXPECT_EQ(out.increment[i], 0.0f);
    }
    EXPECT_EQ(b.loop.fault_reason, c.want);
    EXPECT_EQ(b.loop.t, 1u) << "a bad frame does not advance the episode";
    // Refused until re-armed, even for a good frame.
    EXPECT_EQ(loop_step(b.model, &b.loop, good_frame(), 3, &out), Status::kFaulted);
    EXPECT_FALSE(out.new_setpoint);
    EXPECT_EQ(out.setpoint[0], held[0]);
    EXPECT_EQ(loop_arm(b.model, &b.loop, 0, 1, false, 4), Status::kOk);
    EXPECT_EQ(loop_step(b.model, &b.loop, good_frame(), 5, &out), Status::kOk);
    EXPECT_TRUE(out.new_setpoint);
  }
}

TEST(SensorContract, BadFirstFrameLeavesNoSetpoint) {
  Bench b;
  SensorFrame bad = good_frame();
  bad.q[1] = kNaN;
  LoopOutput out;
  EXPECT_EQ(loop_step(b.model, &b.loop, bad, 1, &out), Status::kSensorNonFinite);
  EXPECT_FALSE(out.new_setpoint);
  EXPECT_FALSE(out.setpoint_valid) << "no safe setpoint exists yet: the servo keeps its own position";
}

TEST(SensorContract, WatchdogFaults) {
  Bench b;
  b.model.params.watchdog_ticks = 10;
  LoopOutput out;
  ASSERT_EQ(loop_step(b.model, &b.loop, good_frame(), 5, &out), Status::kOk);
  EXPECT_EQ(loop_poll(b.model, &b.loop, 15, &out), Status::kOk);
  EXPECT_EQ(loop_poll(b.model, &b.loop, 16, &out), Status::kSensorTimeout);
  EXPECT_EQ(out.state, LoopState::kFault);
  EXPECT_FALSE(out.new_setpoint);
}

}  // namespace
}  // namespace gpsplace
