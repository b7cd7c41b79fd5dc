#pragma once
// A bump allocator over caller-provided memory: the only source of mutable runtime memory.
// Allocations are 16-byte aligned and never freed individually; re-initialise the arena to
// reuse it. Ownership of the memory stays with the caller.
#include <stddef.h>
#include <stdint.h>

namespace gpsplace {

constexpr size_t kArenaAlignment = 16;

struct Arena {
  uint8_t* base;    // first 16-byte aligned address of the caller's memory
  size_t capacity;  // bytes usable from base
  size_t used;      // bytes handed out, including alignment padding
};

// The bytes `count` floats take in an arena, padding included.
constexpr size_t arena_float_bytes(size_t count) {
  return (count * sizeof(float) + kArenaAlignment - 1) / kArenaAlignment * kArenaAlignment;
}

// Slack to add to a byte count when the caller's memory may not be 16-byte aligned.
constexpr size_t kArenaAlignmentSlack = kArenaAlignment - 1;

void arena_init(Arena* arena, void* memory, size_t bytes);

// `count` floats, zeroed, or null when the arena is too small.
float* arena_alloc_floats(Arena* arena, size_t count);

}  // namespace gpsplace
