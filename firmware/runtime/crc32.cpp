// CRC-32 (crc32.hpp), bitwise with a 16-entry nibble table: 64 bytes of flash, two table
// lookups per byte. The loader runs it once per blob, so speed is secondary to size.
#include "gpsplace/crc32.hpp"

namespace gpsplace {
namespace {

// kNibble[i] is the CRC register update for the low nibble i under polynomial 0xEDB88320.
constexpr uint32_t kNibble[16] = {
    0x00000000u, 0x1db71064u, 0x3b6e20c8u, 0x26d930acu, 0x76dc4190u, 0x6b6b51f4u,
    0x4db26158u, 0x5005713cu, 0xedb88320u, 0xf00f9344u, 0xd6d6a3e8u, 0xcb61b38cu,
    0x9b64c2b0u, 0x86d3d2d4u, 0xa00ae278u, 0xbdbdf21cu,
};

}  // namespace

uint32_t crc32_update(uint32_t crc, const uint8_t* bytes, size_t size) {
  uint32_t c = ~crc;
  for (size_t i = 0; i < size; ++i) {
    c ^= bytes[i];
    c = (c >> 4) ^ kNibble[c & 15u];
    c = (c >> 4) ^ kNibble[c & 15u];
  }
  return ~c;
}

}  // namespace gpsplace
