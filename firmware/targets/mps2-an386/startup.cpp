// Reset and exception vectors for the Cortex-M4F: enables the FPU, copies .data from flash,
// zeroes .bss, runs static constructors, then calls firmware_main() and reports its return
// value as the semihosting exit code. Every other exception ends the run with kExitFault.
#include <stdint.h>

#include "console.hpp"
#include "semihosting.hpp"

extern "C" {
extern uint32_t __data_load_start, __data_start, __data_end, __bss_start, __bss_end, __stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

// Provided by each image.
int firmware_main();

[[noreturn]] void Reset_Handler();
[[noreturn]] void Fault_Handler();
}

namespace {

constexpr uint32_t kCpacrAddress = 0xE000ED88u;  // Coprocessor Access Control Register
constexpr uint32_t kCp10Cp11FullAccess = 0xFu << 20;

}  // namespace

extern "C" void Reset_Handler() {
  *reinterpret_cast<volatile uint32_t*>(kCpacrAddress) |= kCp10Cp11FullAccess;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
  const uint32_t* src = &__data_load_start;
  for (uint32_t* dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (uint32_t* dst = &__bss_start; dst < &__bss_end;) *dst++ = 0;
  for (void (**ctor)() = __init_array_start; ctor < __init_array_end; ++ctor) (*ctor)();
  gpsplace::board::semihost_exit(firmware_main());
}

extern "C" void Fault_Handler() {
  uint32_t ipsr;
  __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
  gpsplace::board::console_write("FAULT: exception ");
  gpsplace::board::console_write_u32(ipsr & 0x1ffu);
  gpsplace::board::console_write("\n");
  gpsplace::board::semihost_exit(gpsplace::board::kExitFault);
}

// Exceptions 0..15 of ARMv7-M; no peripheral interrupt is enabled by these images.
__attribute__((section(".isr_vector"), used)) void* const kVectorTable[16] = {
    &__stack_top,
    reinterpret_cast<void*>(Reset_Handler),
    reinterpret_cast<void*>(Fault_Handler),  // NMI
    reinterpret_cast<void*>(Fault_Handler),  // HardFault
    reinterpret_cast<void*>(Fault_Handler),  // MemManage
    reinterpret_cast<void*>(Fault_Handler),  // BusFault
    reinterpret_cast<void*>(Fault_Handler),  // UsageFault
    nullptr, nullptr, nullptr, nullptr,
    reinterpret_cast<void*>(Fault_Handler),  // SVCall
    reinterpret_cast<void*>(Fault_Handler),  // DebugMonitor
    nullptr,
    reinterpret_cast<void*>(Fault_Handler),  // PendSV
    reinterpret_cast<void*>(Fault_Handler),  // SysTick
};
