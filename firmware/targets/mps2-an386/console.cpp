// Console formatting (console.hpp).
#include "console.hpp"

#include "semihosting.hpp"

namespace gpsplace::board {

void console_write(const char* text) { semihost_write0(text); }

void console_write_u32(uint32_t value) {
  char digits[11];
  int pos = 10;
  digits[pos] = '\0';
  do {
    digits[--pos] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value != 0);
  semihost_write0(digits + pos);
}

void console_write_i32(int32_t value) {
  if (value < 0) {
    semihost_write0("-");
    console_write_u32(static_cast<uint32_t>(-(value + 1)) + 1u);
  } else {
    console_write_u32(static_cast<uint32_t>(value));
  }
}

void console_write_hex64(uint64_t value) {
  char digits[17];
  for (int i = 0; i < 16; ++i) {
    const unsigned d = static_cast<unsigned>((value >> (60 - 4 * i)) & 15u);
    digits[i] = static_cast<char>(d < 10 ? '0' + d : 'a' + d - 10);
  }
  digits[16] = '\0';
  semihost_write0(digits);
}

void console_write_hex32(uint32_t value) {
  char digits[9];
  for (int i = 0; i < 8; ++i) {
    const unsigned d = (value >> (28 - 4 * i)) & 15u;
    digits[i] = static_cast<char>(d < 10 ? '0' + d : 'a' + d - 10);
  }
  digits[8] = '\0';
  semihost_write0(digits);
}

}  // namespace gpsplace::board
