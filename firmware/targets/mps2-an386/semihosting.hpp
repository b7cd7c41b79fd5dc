#pragma once
// ARM semihosting (BKPT 0xAB on M-profile): the image's only channel to the host under
// `qemu-system-arm -semihosting-config enable=on,target=native`. QEMU prints the output on its
// stderr and returns the exit code as its own.
#include <stdint.h>

namespace gpsplace::board {

constexpr int kExitPass = 0;
constexpr int kExitFail = 1;
constexpr int kExitFault = 3;  // a processor fault handler ran

// Writes a NUL-terminated string (SYS_WRITE0).
void semihost_write0(const char* text);

// Ends the emulation with `code` as QEMU's exit status (SYS_EXIT_EXTENDED, reason
// ADP_Stopped_ApplicationExit).
[[noreturn]] void semihost_exit(int code);

}  // namespace gpsplace::board
