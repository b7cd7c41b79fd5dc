// libFuzzer harness: the parameter-blob loader and validator (blob_load), and on every accepted
// blob what the target then does with it without further checks: one TVLG step per condition
// (first and last time step, with and without noise), the control loop for one tick, and —
// when the blob has the CNN sections — cnn_prepare and one inference on a small image.
//
// The input is a blob. The bytes are copied into a heap buffer of exactly their size, so that
// any read past the end hits AddressSanitizer's redzone. The custom mutator re-seals the CRC of
// most mutants (15 of 16), so that mutations reach the section validators instead of stopping
// at the checksum; the others exercise the CRC check itself.
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gpsplace/arena.hpp"
#include "gpsplace/blob.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/cnn.hpp"
#include "gpsplace/crc32.hpp"
#include "gpsplace/loop.hpp"
#include "gpsplace/rng.hpp"
#include "gpsplace/state.hpp"
#include "gpsplace/status.hpp"
#include "gpsplace/tvlg.hpp"

#ifndef GPSPLACE_FUZZ_REPLAY
extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);
#endif

namespace {

using namespace gpsplace;

// A broken invariant: print what and abort (libFuzzer saves the input as a crash).
#define FUZZ_CHECK(cond, what)                                                     \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      fprintf(stderr, "fuzz_blob_loader: invariant failed: %s (%s)\n", what, #cond); \
      abort();                                                                     \
    }                                                                              \
  } while (0)

bool finite(float v) { return v == v && v - v == 0.0f; }

// Heap memory of exactly `bytes` bytes (never zero-sized), freed on scope exit.
struct Heap {
  explicit Heap(size_t bytes) : p(static_cast<uint8_t*>(malloc(bytes ? bytes : 1))) {}
  ~Heap() { free(p); }
  Heap(const Heap&) = delete;
  Heap& operator=(const Heap&) = delete;
  uint8_t* p;
};

void check_setpoint(const BlobView& v, const float* theta, const float* inc, const float* sp) {
  for (uint32_t i = 0; i < v.safety.joints; ++i) {
    FUZZ_CHECK(finite(sp[i]) && finite(inc[i]), "setpoint finite");
    FUZZ_CHECK(sp[i] >= v.safety.lower[i] && sp[i] <= v.safety.upper[i], "setpoint within limits");
    (void)theta;
  }
}

// A step either succeeds with a finite setpoint within the limits, or refuses an action that
// overflowed (finite gains of 1e38 at a state of 1e38 rad) and writes the hold: no step.
void check_step(const BlobView& v, Status st, const float* theta, const float* inc, const float* sp,
                const char* what) {
  FUZZ_CHECK(st == Status::kOk || st == Status::kNonFiniteAction, what);
  check_setpoint(v, theta, inc, sp);
  if (st == Status::kNonFiniteAction) {
    for (uint32_t i = 0; i < v.safety.joints; ++i) {
      const float held = theta[i] > v.safety.upper[i]   ? v.safety.upper[i]
                         : theta[i] < v.safety.lower[i] ? v.safety.lower[i]
                                                        : theta[i];
      FUZZ_CHECK(sp[i] == held, "a refused action holds theta");
    }
  }
}

void exercise_tvlg(const BlobView& v) {
  const size_t arena_bytes = runtime_arena_bytes(v);
  Heap memory(arena_bytes);
  Arena arena;
  arena_init(&arena, memory.p, arena_bytes);
  TvlgWorkspace ws;
  FUZZ_CHECK(tvlg_workspace_init(v, &arena, &ws) == Status::kOk, "workspace fits runtime_arena_bytes");
  float x[kMaxStateDim], theta[kMaxJoints], inc[kMaxJoints], sp[kMaxJoints];
  for (uint32_t j = 0; j < v.tvlg.state_dim; ++j) x[j] = 0.25f - 0.01f * static_cast<float>(j);
  for (uint32_t i = 0; i < v.safety.joints; ++i) {
    theta[i] = 0.5f * v.safety.lower[i] + 0.5f * v.safety.upper[i];
  }
  Rng rng;
  rng_seed(&rng, 7);
  for (uint32_t c = 0; c < v.tvlg.conditions; ++c) {
    check_step(v, tvlg_step(v, &ws, c, 0, x, theta, &rng, inc, sp), theta, inc, sp, "tvlg_step t=0");
    check_step(v, tvlg_step(v, &ws, c, v.tvlg.horizon - 1, x, theta, nullptr, inc, sp), theta, inc, sp,
               "tvlg_step t=T-1");
  }
  FUZZ_CHECK(tvlg_step(v, &ws, v.tvlg.conditions, 0, x, theta, nullptr, inc, sp) ==
                 Status::kConditionOutOfRange, "condition M refused");
  FUZZ_CHECK(tvlg_step(v, &ws, 0, v.tvlg.horizon, x, theta, nullptr, inc, sp) ==
                 Status::kTimeOutOfRange, "time T refused");
}

void exercise_loop(const BlobView& v) {
  const size_t arena_bytes = runtime_arena_bytes(v);
  Heap memory(arena_bytes);
  Arena arena;
  arena_init(&arena, memory.p, arena_bytes);
  const LoopModel model{&v, loop_default_params()};
  Loop loop;
  FUZZ_CHECK(loop_boot(model, &loop, &arena) == Status::kOk, "loop_boot");
  FUZZ_CHECK(loop_arm(model, &loop, v.tvlg.conditions - 1, 3, true, 0) == Status::kOk, "loop_arm");
  SensorFrame frame;
  memset(&frame, 0, sizeof frame);
  for (uint32_t i = 0; i < v.safety.joints; ++i) {
    frame.q[i] = 0.5f * v.safety.lower[i] + 0.5f * v.safety.upper[i];
    frame.qd[i] = 0.1f;
  }
  frame.flange_rotation[0] = frame.flange_rotation[4] = frame.flange_rotation[8] = 1.0f;
  frame.flange_position[2] = 0.5f;
  LoopOutput out;
  const Status st = loop_step(model, &loop, frame, 1, &out);
  if (st == Status::kOk) {
    FUZZ_CHECK(out.new_setpoint && out.setpoint_valid, "a good tick yields a setpoint");
    check_setpoint(v, frame.q, out.increment, out.setpoint);
  } else {
    FUZZ_CHECK(!out.new_setpoint, "a refused tick yields no setpoint");
  }
}

const SectionInfo* find_section(const BlobView& v, uint32_t type) {
  for (uint32_t i = 0; i < v.section_count; ++i) {
    if (v.sections[i].type == type) return &v.sections[i];
  }
  return nullptr;
}

// The CNN sections of an accepted blob: validated again on their own (the view must agree),
// prepared in an arena of exactly cnn_arena_bytes, then one inference on an image of the
// model's size when that is small (and one refused image of the wrong size).
void exercise_cnn(const BlobView& v) {
  const SectionInfo* cnn = find_section(v, kSectionCnnPolicy);
  const SectionInfo* norm = find_section(v, kSectionObservationNormalisation);
  if (cnn == nullptr || norm == nullptr) return;
  CnnModelView model;
  memset(&model, 0, sizeof model);
  if (validate_cnn_section(v.bytes + cnn->offset, cnn->length, &model) != CnnStatus::kOk) return;
  ObservationNormalisationView n;
  memset(&n, 0, sizeof n);
  if (validate_observation_normalisation_section(v.bytes + norm->offset, norm->length, &n) !=
      CnnStatus::kOk) {
    return;
  }
  if (cnn_attach_normalisation(&model, n) != CnnStatus::kOk) return;
  const CnnDims& d = model.dims;
  const uint64_t image_bytes = static_cast<uint64_t>(d.image_height) * d.image_width * d.image_channels;
  const size_t arena_bytes = cnn_arena_bytes(model);
  if (arena_bytes > (64u << 20) || image_bytes > 64u * 64u * 4u) return;  // keep executions fast
  Heap arena(arena_bytes);
  CnnWorkspace ws;
  FUZZ_CHECK(cnn_prepare(model, arena.p, arena_bytes, &ws) == CnnStatus::kOk, "cnn_prepare");
  Heap image(static_cast<size_t>(image_bytes));
  for (uint64_t b = 0; b < image_bytes; ++b) image.p[b] = static_cast<uint8_t>(b * 37u + 11u);
  float joints[kCnnMaxJointDim];
  for (uint32_t j = 0; j < d.joint_dim; ++j) joints[j] = 0.1f * static_cast<float>(j) - 0.3f;
  float action[kCnnMaxActionDim];
  const CnnImage img{image.p, d.image_height, d.image_width, d.image_channels};
  FUZZ_CHECK(cnn_infer(model, ws, img, joints, action) == CnnStatus::kOk, "cnn_infer");
  const CnnImage wrong{image.p, d.image_height, d.image_width + 1, d.image_channels};
  FUZZ_CHECK(cnn_infer(model, ws, wrong, joints, action) == CnnStatus::kImageSizeMismatch,
             "wrong image size refused");
}

}  // namespace

// Not part of the replay build (tests/badinput), which calls the entry point directly.
#ifndef GPSPLACE_FUZZ_REPLAY
extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size,
                                          unsigned int seed) {
  size = LLVMFuzzerMutate(data, size, max_size);
  if (seed % 16 != 0 && size >= kBlobHeaderSize) {
    uint32_t total = read_u32_le(data + header_offset::kTotalSize);
    if (total > size) total = static_cast<uint32_t>(size);
    if (total >= kBlobCrcStart) {
      write_u32_le(data + header_offset::kCrc, crc32_update(0, data + kBlobCrcStart, total - kBlobCrcStart));
    }
  }
  return size;
}
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Heap bytes(size);
  if (size != 0) memcpy(bytes.p, data, size);
  FUZZ_CHECK(reinterpret_cast<uintptr_t>(bytes.p) % 4 == 0, "malloc alignment");
  BlobView view;
  BlobError error;
  const Status st = blob_load(bytes.p, size, &view, &error);
  FUZZ_CHECK(error.status == st, "error.status is the returned status");
  FUZZ_CHECK(strcmp(status_name(st), "kUnknownStatus") != 0, "status has a name");
  FUZZ_CHECK(error.field != nullptr, "error.field set");
  if (st != Status::kOk) {
    FUZZ_CHECK(error.offset < (size > kBlobHeaderSize ? size : kBlobHeaderSize), "error offset inside the blob");
    FUZZ_CHECK(error.field[0] != '\0', "error names a field");
    return 0;
  }
  // Accepted: the view is consistent with the blob it came from.
  FUZZ_CHECK(view.total_size <= size, "total_size inside the buffer");
  FUZZ_CHECK(view.tvlg.action_dim == view.safety.joints, "dU == n");
  FUZZ_CHECK(view.tvlg.state_dim == view.layout.state_dim, "dX consistent");
  exercise_tvlg(view);
  exercise_loop(view);
  exercise_cnn(view);
  // A buffer one byte shorter than total_size is refused.
  FUZZ_CHECK(blob_load(bytes.p, view.total_size - 1, &view, &error) == Status::kTruncated,
             "short buffer refused");
  return 0;
}
