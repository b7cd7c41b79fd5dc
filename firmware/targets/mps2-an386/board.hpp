#pragma once
// Memory map of QEMU's mps2-an386 (ARM MPS2 with the AN386 Cortex-M4 FPGA image) as the gpsplace
// images use it: 4 MB code SSRAM at 0x0 and 4 MB data SSRAM at 0x20000000, SysTick clocked by the
// 25 MHz system clock. The top megabyte of the code region receives host files through
// `qemu-system-arm -device loader,file=FILE,addr=ADDR,force-raw=on`.
#include <stdint.h>

namespace gpsplace::board {

constexpr uint32_t kBlobAddress = 0x00300000u;    // parameter blob (blob.hpp)
constexpr uint32_t kBlobCapacity = 0x00080000u;   // 512 KB
constexpr uint32_t kReplayAddress = 0x00380000u;  // replay input (replay.hpp)
constexpr uint32_t kReplayCapacity = 0x00080000u; // 512 KB
constexpr uint32_t kSystemClockHz = 25000000u;

}  // namespace gpsplace::board
