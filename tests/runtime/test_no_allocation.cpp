// The runtime's hot path never allocates: while armed, any call of malloc (and therefore of
// operator new, which libstdc++ implements with malloc) aborts the process. Covered: blob load,
// arena and workspace set-up, loop boot/arm, noisy TVLG steps through the loop, replay.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>

#include "blob_writer.hpp"
#include "demo_vectors.hpp"
#include "gpsplace/loop.hpp"
#include "gpsplace/replay.hpp"

namespace {
std::atomic<bool> g_armed{false};

[[noreturn]] void allocation_in_hot_path() {
  g_armed = false;
  std::fputs("allocation in the runtime hot path\n", stderr);
  std::abort();
}
}  // namespace

#if !defined(__SANITIZE_ADDRESS__)
// glibc's allocator entry points, wrapped.
extern "C" void* __libc_malloc(size_t);
extern "C" void* __libc_calloc(size_t, size_t);
extern "C" void* __libc_realloc(void*, size_t);
extern "C" void* malloc(size_t size) {
  if (g_armed) allocation_in_hot_path();
  return __libc_malloc(size);
}
extern "C" void* calloc(size_t n, size_t size) {
  if (g_armed) allocation_in_hot_path();
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, size_t size) {
  if (g_armed) allocation_in_hot_path();
  return __libc_realloc(p, size);
}
#else
// Under AddressSanitizer malloc belongs to the sanitizer: watch its allocation hook, a weak
// function it calls on every malloc, calloc, realloc and operator new.
extern "C" void __sanitizer_malloc_hook(const volatile void*, size_t) {
  if (g_armed) allocation_in_hot_path();
}
#endif

namespace gpsplace {
namespace {

struct Armed {
  Armed() { g_armed = true; }
  ~Armed() { g_armed = false; }
};

TEST(NoAllocation, HookCatchesAnAllocation) {
  EXPECT_DEATH(
      {
        Armed armed;
        volatile int* p = new int(3);
        (void)p;
      },
      "allocation in the runtime hot path");
}

TEST(NoAllocation, LoadStepAndReplayDoNotAllocate) {
  const std::vector<uint8_t> bytes = host::write_blob(host::demo_blob_spec(7));
  const std::vector<uint8_t> replay = host::demo_replay_input(4, 20, 6, 3);
  alignas(16) static uint8_t arena_memory[2048];
  SensorFrame frame{};
  for (int i = 0; i < 6; ++i) frame.q[i] = 0.1f * i;
  for (int e = 0; e < 9; e += 4) frame.flange_rotation[e] = 1.0f;
  uint32_t setpoints = 0;
  ReplayResult result{};
  {
    Armed armed;
    BlobView view;
    if (blob_load(bytes.data(), bytes.size(), &view, nullptr) != Status::kOk) std::abort();
    Arena arena;
    arena_init(&arena, arena_memory, sizeof arena_memory);
    const LoopModel model{&view, loop_default_params()};
    Loop loop;
    if (loop_boot(model, &loop, &arena) != Status::kOk) std::abort();
    for (uint32_t c = 0; c < 4; ++c) {
      if (loop_arm(model, &loop, c, 100 + c, true, 0) != Status::kOk) std::abort();
      for (uint32_t t = 0; t < 20; ++t) {
        LoopOutput out;
        if (loop_step(model, &loop, frame, t + 1, &out) == Status::kOk) ++setpoints;
      }
    }
    arena_init(&arena, arena_memory, sizeof arena_memory);
    if (replay_run(view, loop_default_params(), replay.data(), replay.size(), &arena, &result) != Status::kOk) {
      std::abort();
    }
  }
  EXPECT_EQ(setpoints, 80u);
  EXPECT_GT(result.new_setpoints, 0u);
}

}  // namespace
}  // namespace gpsplace
