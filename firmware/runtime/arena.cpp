// Bump allocator (arena.hpp).
#include "gpsplace/arena.hpp"

#include <string.h>

namespace gpsplace {

void arena_init(Arena* arena, void* memory, size_t bytes) {
  const uintptr_t start = reinterpret_cast<uintptr_t>(memory);
  const uintptr_t aligned = (start + kArenaAlignment - 1) & ~static_cast<uintptr_t>(kArenaAlignment - 1);
  const size_t skip = static_cast<size_t>(aligned - start);
  arena->base = static_cast<uint8_t*>(memory) + (memory != nullptr && skip <= bytes ? skip : 0);
  arena->capacity = (memory != nullptr && skip <= bytes) ? bytes - skip : 0;
  arena->used = 0;
}

float* arena_alloc_floats(Arena* arena, size_t count) {
  const size_t bytes = arena_float_bytes(count);
  if (arena == nullptr || arena->base == nullptr || bytes > arena->capacity - arena->used) {
    return nullptr;
  }
  uint8_t* p = arena->base + arena->used;
  arena->used += bytes;
  memset(p, 0, bytes);
  return reinterpret_cast<float*>(p);
}

}  // namespace gpsplace
