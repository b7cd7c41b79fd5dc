// Instruction counts of the runtime hot paths on the Cortex-M4F, for
// `qemu-system-arm -icount shift=0` (virtual time advances exactly 1 ns per executed
// instruction, so the SysTick counter, clocked by the 25 MHz system clock, counts one tick per
// 40 instructions).
//
// Method: SysTick runs free from 0xFFFFFF (24 bits); each measurement reads it before and after
// running an operation K times and once with K = 0 (same code, no iterations); the difference
// over K, times instructions per tick, is the cost of one operation including its call and
// loop overhead. Instructions per tick are calibrated, not assumed: an asm loop of exactly two
// instructions per iteration (subs + bne) runs 2^20 times. Results are printed ×10 (one decimal).
#include <string.h>

#include "console.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/loop.hpp"
#include "gpsplace/tvlg.hpp"
#include "portable/fixtures.hpp"
#include "semihosting.hpp"

namespace {

using namespace gpsplace;
using namespace gpsplace::board;
using namespace gpsplace::testing;

volatile uint32_t* const kSystCsr = reinterpret_cast<volatile uint32_t*>(0xE000E010u);
volatile uint32_t* const kSystRvr = reinterpret_cast<volatile uint32_t*>(0xE000E014u);
volatile uint32_t* const kSystCvr = reinterpret_cast<volatile uint32_t*>(0xE000E018u);

uint32_t ticks_now() { return *kSystCvr; }
uint32_t ticks_between(uint32_t start, uint32_t end) { return (start - end) & 0x00ffffffu; }  // counts down

Fixture g_fixture;
alignas(16) uint8_t g_blob[kFixtureMaxBlobBytes];
alignas(16) uint8_t g_arena[1024];
size_t g_blob_size = 0;
BlobView g_view;
TvlgWorkspace g_ws;
Loop g_loop;
LoopModel g_model;
SensorFrame g_frame;
float g_x[32], g_theta[8], g_inc[8], g_sp[8];
Rng g_rng;

__attribute__((noinline)) void calibration_loop(uint32_t iterations) {
  __asm__ volatile(
      "1:\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b\n\t"
      : "+r"(iterations)::"cc");
}

__attribute__((noinline)) void op_step_noise(uint32_t i) {
  tvlg_step(g_view, &g_ws, i & 3u, i % 20u, g_x, g_theta, &g_rng, g_inc, g_sp);
}
__attribute__((noinline)) void op_step_mean(uint32_t i) {
  tvlg_step(g_view, &g_ws, i & 3u, i % 20u, g_x, g_theta, nullptr, g_inc, g_sp);
}
__attribute__((noinline)) void op_gaussian(uint32_t) { g_x[31] = rng_gaussian(&g_rng); }
__attribute__((noinline)) void op_build_state(uint32_t) { build_state(g_view.layout, g_frame, g_x); }
__attribute__((noinline)) void op_loop_tick(uint32_t i) {
  if (g_loop.state != LoopState::kRunning) loop_arm(g_model, &g_loop, i & 3u, i, true, i);
  LoopOutput out;
  loop_step(g_model, &g_loop, g_frame, i + 1, &out);
}
__attribute__((noinline)) void op_blob_load(uint32_t) {
  BlobView view;
  blob_load(g_blob, g_blob_size, &view, nullptr);
}
__attribute__((noinline)) void op_empty(uint32_t) { __asm__ volatile("" ::: "memory"); }

uint32_t run_ticks(void (*op)(uint32_t), uint32_t count) {
  const uint32_t start = ticks_now();
  for (uint32_t i = 0; i < count; ++i) op(i);
  return ticks_between(start, ticks_now());
}

// Instructions per operation, x10.
uint64_t measure(void (*op)(uint32_t), uint32_t count, uint64_t cal_insns, uint64_t cal_ticks) {
  const uint32_t with = run_ticks(op, count);
  const uint32_t without = run_ticks(op, 0);
  const uint64_t net = with > without ? with - without : 0;
  return (net * cal_insns * 10 + cal_ticks * count / 2) / (cal_ticks * count);
}

void print_tenths(const char* name, uint64_t tenths) {
  console_write(name);
  console_write("=");
  console_write_u32(static_cast<uint32_t>(tenths / 10));
  console_write(".");
  console_write_u32(static_cast<uint32_t>(tenths % 10));
  console_write(" insn\n");
}

}  // namespace

extern "C" int firmware_main() {
  if (!make_fixture(kUr10Dims, 1, &g_fixture)) return kExitFail;
  g_blob_size = encode_fixture(g_fixture, g_blob, sizeof g_blob);
  if (blob_load(g_blob, g_blob_size, &g_view, nullptr) != Status::kOk) return kExitFail;
  Arena arena;
  arena_init(&arena, g_arena, sizeof g_arena);
  if (tvlg_workspace_init(g_view, &arena, &g_ws) != Status::kOk) return kExitFail;
  alignas(16) static uint8_t loop_arena_memory[1024];
  Arena loop_arena;
  arena_init(&loop_arena, loop_arena_memory, sizeof loop_arena_memory);
  g_model = LoopModel{&g_view, loop_default_params()};
  if (loop_boot(g_model, &g_loop, &loop_arena) != Status::kOk) return kExitFail;
  rng_seed(&g_rng, 1);
  Rng frame_rng;
  rng_seed(&frame_rng, 2);
  make_frame(&frame_rng, 6, &g_frame);
  build_state(g_view.layout, g_frame, g_x);
  memcpy(g_theta, g_frame.q, sizeof g_frame.q);

  *kSystRvr = 0x00ffffffu;
  *kSystCvr = 0;
  *kSystCsr = 0x5u;  // enable, processor clock, no interrupt
  calibration_loop(1000);  // let the counter start from its reload value

  const uint32_t cal_iterations = 1u << 20;
  const uint32_t start = ticks_now();
  calibration_loop(cal_iterations);
  const uint64_t cal_ticks = ticks_between(start, ticks_now());
  const uint64_t cal_insns = 2ull * cal_iterations;
  if (cal_ticks == 0) {
    console_write("SysTick does not advance: run with -icount shift=0\n");
    return kExitFail;
  }
  print_tenths("instructions_per_systick", cal_insns * 10 / cal_ticks);
  print_tenths("tvlg_step_noise", measure(op_step_noise, 20000, cal_insns, cal_ticks));
  print_tenths("tvlg_step_mean", measure(op_step_mean, 20000, cal_insns, cal_ticks));
  print_tenths("gaussian_draw", measure(op_gaussian, 50000, cal_insns, cal_ticks));
  print_tenths("build_state", measure(op_build_state, 20000, cal_insns, cal_ticks));
  print_tenths("loop_tick_noise", measure(op_loop_tick, 20000, cal_insns, cal_ticks));
  print_tenths("blob_load_4x20", measure(op_blob_load, 20, cal_insns, cal_ticks));
  print_tenths("call_overhead", measure(op_empty, 20000, cal_insns, cal_ticks));
  return kExitPass;
}
