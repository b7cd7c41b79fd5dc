#pragma once
// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, initial value and final xor 0xFFFFFFFF),
// the checksum zlib and PNG use: crc32("123456789") == 0xCBF43926.
#include <stddef.h>
#include <stdint.h>

namespace gpsplace {

// Continues a CRC over `size` more bytes; start with crc = 0. crc32_update(0, p, n) is the CRC
// of n bytes, and crc32_update(crc32_update(0, a, n), b, m) that of a followed by b.
uint32_t crc32_update(uint32_t crc, const uint8_t* bytes, size_t size);

}  // namespace gpsplace
