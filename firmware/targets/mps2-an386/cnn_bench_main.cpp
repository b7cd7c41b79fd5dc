// gpsplace_cnn_bench.elf: instructions per CNN inference on the Cortex-M4F, float and int8, on
// the golden networks (tests/cnn: cnn_golden_vectors.hpp; Table I's and the soft-argmax variant,
// whose softmax is not counted as multiply-accumulates), for `qemu-system-arm -icount shift=0`.
//
// Method (as tests/runtime/target/bench_main.cpp): under -icount shift=0 one instruction is 1 ns
// of virtual time and SysTick counts the 25 MHz clock, so instructions per tick are calibrated
// with an asm loop of exactly two instructions per iteration; an inference costs
// (ticks for K runs − ticks for 0 runs) × instructions per tick / K. Multiply-accumulates are
// counted from the network's dimensions (conv 3×3 same padding, FC layers), so the report gives
// instructions per MAC. Instructions printed with one decimal, instructions per MAC rounded to
// two (the int8 kernels are the DSP-extension ones, cnn_kernels_s8_dsp.cpp, unless the firmware
// was configured with -DGPSPLACE_CNN_S8_KERNELS=portable).
#include "cnn_golden_vectors.hpp"
#include "console.hpp"
#include "gpsplace/cnn.hpp"
#include "semihosting.hpp"

namespace {

using namespace gpsplace;
using namespace gpsplace::board;

volatile uint32_t* const kSystCsr = reinterpret_cast<volatile uint32_t*>(0xE000E010u);
volatile uint32_t* const kSystRvr = reinterpret_cast<volatile uint32_t*>(0xE000E014u);
volatile uint32_t* const kSystCvr = reinterpret_cast<volatile uint32_t*>(0xE000E018u);

uint32_t ticks_now() { return *kSystCvr; }
uint32_t ticks_between(uint32_t start, uint32_t end) { return (start - end) & 0x00ffffffu; }

alignas(16) uint8_t g_arena[kCnnGoldenArenaBytes];
CnnModelView g_model;
CnnWorkspace g_ws;
float g_action[kCnnGoldenActionDim];

__attribute__((noinline)) void calibration_loop(uint32_t iterations) {
  __asm__ volatile(
      "1:\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b\n\t"
      : "+r"(iterations)::"cc");
}

__attribute__((noinline)) void infer_times(uint32_t count) {
  for (uint32_t i = 0; i < count; ++i) {
    const uint32_t s = i % kCnnGoldenSamples;
    const CnnImage image{kCnnGoldenImages + s * kCnnGoldenImageBytes, kCnnGoldenImageHeight,
                         kCnnGoldenImageWidth, kCnnGoldenImageChannels};
    cnn_infer(g_model, g_ws, image, kCnnGoldenJoints + s * kCnnGoldenJointDim, g_action);
  }
}

// Multiply-accumulates of one inference (3×3 "same" convolutions, then the FC layers).
uint32_t macs(const CnnDims& d) {
  const uint32_t conv1 = d.image_height * d.image_width * d.image_channels * 9u * d.conv1_channels;
  const uint32_t conv2 = cnn_pool1_height(d) * cnn_pool1_width(d) * d.conv1_channels * 9u * d.conv2_channels;
  const uint32_t flat = cnn_flat_features(d);
  const uint32_t fc1 = d.fc1_outputs > 0 ? flat * d.fc1_outputs : 0u;
  const uint32_t fc2_in = (d.fc1_outputs > 0 ? d.fc1_outputs : flat) + d.joint_dim;
  return conv1 + conv2 + fc1 + fc2_in * d.fc2_outputs + d.fc2_outputs * d.action_dim;
}

bool prepare(const uint8_t* section, uint32_t length) {
  ObservationNormalisationView norm;
  return validate_cnn_section(section, length, &g_model) == CnnStatus::kOk &&
         validate_observation_normalisation_section(kCnnGoldenNormalisationSection,
                                                    sizeof(kCnnGoldenNormalisationSection),
                                                    &norm) == CnnStatus::kOk &&
         cnn_attach_normalisation(&g_model, norm) == CnnStatus::kOk &&
         cnn_prepare(g_model, g_arena, sizeof(g_arena), &g_ws) == CnnStatus::kOk;
}

// value / scale with log10(scale) decimals (scale 10 or 100).
void print_fixed(uint64_t value, uint32_t scale) {
  console_write_u32(static_cast<uint32_t>(value / scale));
  console_write(".");
  const uint32_t frac = static_cast<uint32_t>(value % scale);
  if (scale == 100u && frac < 10u) console_write("0");
  console_write_u32(frac);
}

}  // namespace

extern "C" int firmware_main() {
  *kSystRvr = 0x00ffffffu;
  *kSystCvr = 0u;
  *kSystCsr = 0x5u;  // enable, processor clock, no interrupt
  constexpr uint32_t kCalibration = 1u << 20;
  uint32_t t0 = ticks_now();
  calibration_loop(kCalibration);
  const uint32_t calib_ticks = ticks_between(t0, ticks_now());
  // Instructions per tick ×1000 (2 instructions per calibration iteration).
  const uint64_t ipt_x1000 = (2ull * kCalibration * 1000ull) / calib_ticks;

  bool ok = true;
  for (uint32_t k = 0; k < kCnnGoldenModelCount; ++k) {
    const CnnGoldenModel& golden = kCnnGoldenModels[k];
    for (int format = 0; format < 2; ++format) {
      const bool is_float = format == 0;
      if (!(is_float ? prepare(golden.float_section, golden.float_bytes)
                     : prepare(golden.int8_section, golden.int8_bytes))) {
        console_write("cnn bench: section rejected\n");
        ok = false;
        continue;
      }
      constexpr uint32_t kRuns = 8;  // 8 inferences of the 16x16 golden network stay within 24 bits
      t0 = ticks_now();
      infer_times(0);
      const uint32_t empty = ticks_between(t0, ticks_now());
      t0 = ticks_now();
      infer_times(kRuns);
      const uint32_t full = ticks_between(t0, ticks_now());
      const uint64_t instructions_x10 = (static_cast<uint64_t>(full - empty) * ipt_x1000) / (100ull * kRuns);
      const uint32_t mac = macs(g_model.dims);
      console_write(is_float ? "cnn_infer_float" : "cnn_infer_int8");
      console_write(" network=");
      console_write(golden.name);
      console_write(" instructions=");
      print_fixed(instructions_x10, 10u);
      console_write(" macs=");
      console_write_u32(mac);
      console_write(" instructions_per_mac=");
      print_fixed((instructions_x10 * 10u + mac / 2u) / mac, 100u);  // rounded to 0.01
      console_write("\n");
    }
  }
  semihost_exit(ok ? 0 : 1);
}
