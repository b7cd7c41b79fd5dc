#pragma once
// Internal to the CNN validators: a cursor over a section payload whose total length has
// already been checked against its dimensions, so every take_* stays in bounds. Each array
// starts at a kCnnArrayAlignment multiple; the bytes padding it to the next multiple must be 0.
#include <stdint.h>

#include "gpsplace/cnn_section.hpp"
#include "gpsplace/cnn_status.hpp"
#include "gpsplace/finite.hpp"

namespace gpsplace {
namespace cnn_detail {

class SectionReader {
 public:
  SectionReader(const uint8_t* payload, uint32_t offset) : payload_(payload), offset_(offset) {}

  // The next array of `count` elements of `element_bytes` each; checks its padding.
  CnnStatus take(uint64_t count, uint32_t element_bytes, const void** out) {
    const uint64_t bytes = count * element_bytes;
    const uint64_t padded = cnn_padded_bytes(bytes);
    for (uint64_t b = bytes; b < padded; ++b) {
      if (payload_[offset_ + b] != 0) return CnnStatus::kPaddingNotZero;
    }
    *out = payload_ + offset_;
    offset_ += padded;
    return CnnStatus::kOk;
  }

  template <typename T>
  CnnStatus take_array(uint64_t count, const T** out) {
    const void* p = nullptr;
    const CnnStatus s = take(count, sizeof(T), &p);
    *out = static_cast<const T*>(p);
    return s;
  }

  uint64_t offset() const { return offset_; }

 private:
  const uint8_t* payload_;
  uint64_t offset_;
};

// Little-endian u32 at p (the runtime supports little-endian targets only, see blob.hpp).
inline uint32_t read_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

}  // namespace cnn_detail
}  // namespace gpsplace
