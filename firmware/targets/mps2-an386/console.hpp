#pragma once
// Text output over semihosting without printf (no heap, no stdio): strings, decimal and
// hexadecimal integers, and float bit patterns.
#include <stdint.h>

namespace gpsplace::board {

void console_write(const char* text);
void console_write_u32(uint32_t value);
void console_write_i32(int32_t value);
void console_write_hex32(uint32_t value);  // 8 lowercase hex digits
void console_write_hex64(uint64_t value);  // 16 lowercase hex digits

}  // namespace gpsplace::board
