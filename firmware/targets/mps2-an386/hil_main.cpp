// HIL controller image: the controller application (firmware/app) on UART0, the blob placed
// at kBlobAddress by `-device loader`. Runs until QEMU is stopped. Prints one line over
// semihosting at boot: "hil: blob=<status> crc=<8 hex> size=<n>".
//
// Clocks: SysTick runs free at the 25 MHz system clock (24-bit, counting down) and is extended
// in software to 64 bits on every read; the main loop reads it at least every millisecond (see
// below), far more often than its 0.67 s wrap. The watchdog tick is that count in ms; the work
// clock is the raw count (under `-icount shift=0` one count is 40 instructions).
//
// Idle: with nothing received the core sleeps in WFI instead of polling the UART, so that an
// emulator does not spend a host core spinning (and QEMU's I/O thread, which delivers each
// received byte, gets the CPU). Wake-up sources are the UART0 RX interrupt and CMSDK TIMER0
// (0x40000000, NVIC IRQ 8) reloading every millisecond for the watchdog. PRIMASK is set: the
// interrupts pend and wake WFI but are never taken (the vector table has no IRQ entries); the
// loop clears them before sleeping, re-checking the UART after the clear so no byte is missed.
// Built with GPSPLACE_HIL_IDLE_POLL=1 (gpsplace_hil_poll.elf) the core polls instead: under
// `-icount` QEMU applies the virtual time skipped during a WFI asynchronously, which can land
// inside a measured span, so instruction counts are taken with the polling image.
#include "board.hpp"
#include "console.hpp"
#include "controller_app.hpp"
#include "main_loop.hpp"
#include "semihosting.hpp"
#include "uart_cmsdk.hpp"

namespace {

using namespace gpsplace;

volatile uint32_t* const kSystCsr = reinterpret_cast<volatile uint32_t*>(0xE000E010u);
volatile uint32_t* const kSystRvr = reinterpret_cast<volatile uint32_t*>(0xE000E014u);
volatile uint32_t* const kSystCvr = reinterpret_cast<volatile uint32_t*>(0xE000E018u);
constexpr uint32_t kSysTickMask = 0x00ffffffu;
constexpr uint32_t kCountsPerMs = board::kSystemClockHz / 1000u;

// CMSDK APB TIMER0 and the NVIC.
struct TimerRegisters {
  volatile uint32_t ctrl;       // bit 0 enable, bit 3 interrupt enable
  volatile uint32_t value;
  volatile uint32_t reload;
  volatile uint32_t intclear;   // read: interrupt status; write 1: clear
};
TimerRegisters* const kTimer0 = reinterpret_cast<TimerRegisters*>(0x40000000u);
constexpr uint32_t kTimer0Irq = 8;
volatile uint32_t* const kNvicIser0 = reinterpret_cast<volatile uint32_t*>(0xE000E100u);
volatile uint32_t* const kNvicIcpr0 = reinterpret_cast<volatile uint32_t*>(0xE000E280u);
constexpr uint32_t kWakeIrqs = (1u << board::kUart0RxIrq) | (1u << kTimer0Irq);

void wake_sources_start() {
  __asm__ volatile("cpsid i" ::: "memory");  // pend, never take
  kTimer0->ctrl = 0;
  kTimer0->reload = kCountsPerMs - 1u;
  kTimer0->value = kCountsPerMs - 1u;
  kTimer0->intclear = 1u;
  kTimer0->ctrl = 0x9u;  // enable, interrupt enable
  *kNvicIcpr0 = kWakeIrqs;
  *kNvicIser0 = kWakeIrqs;
}

#ifndef GPSPLACE_HIL_IDLE_POLL
#define GPSPLACE_HIL_IDLE_POLL 0
#endif

// Sleeps until a byte arrives or the next millisecond tick (returns at once when polling).
void wait_for_byte_or_tick() {
  if (GPSPLACE_HIL_IDLE_POLL) return;
  board::uart_clear_rx_interrupt();
  kTimer0->intclear = 1u;
  *kNvicIcpr0 = kWakeIrqs;
  if (board::uart_rx_ready()) return;  // arrived before the clear took effect
  __asm__ volatile("dsb\n\twfi" ::: "memory");
}

struct SysTickClock {
  uint32_t last;   // CVR at the previous read
  uint64_t total;  // counts since start
};
SysTickClock g_clock;

alignas(16) uint8_t g_arena[4096];
app::ControllerApp g_app;

void clock_start() {
  *kSystRvr = kSysTickMask;
  *kSystCvr = 0;
  *kSystCsr = 0x5u;  // enable, processor clock, no interrupt
  g_clock.last = *kSystCvr;
  g_clock.total = 0;
}

uint64_t clock_counts() {
  const uint32_t now = *kSystCvr;
  g_clock.total += (g_clock.last - now) & kSysTickMask;  // counts down
  g_clock.last = now;
  return g_clock.total;
}

int32_t uart_read_some(void*, uint8_t* buffer, size_t capacity) {
  size_t got = 0;
  while (got < capacity && board::uart_try_read(buffer + got)) ++got;
  if (got == 0) wait_for_byte_or_tick();
  return static_cast<int32_t>(got);
}

bool uart_write_all(void*, const uint8_t* bytes, size_t size) {
  board::uart_write(bytes, size);
  return true;
}

uint32_t now_ms(void*) { return static_cast<uint32_t>(clock_counts() / kCountsPerMs); }
uint32_t work_counts(void*) { return static_cast<uint32_t>(clock_counts()); }

}  // namespace

extern "C" int firmware_main() {
  using namespace gpsplace::board;
  clock_start();
  uart_init();
  wake_sources_start();
  const Status loaded = app::app_init(&g_app, reinterpret_cast<const uint8_t*>(kBlobAddress), kBlobCapacity,
                                      g_arena, sizeof g_arena, kSystemClockHz);
  console_write("hil: blob=");
  console_write(status_name(loaded));
  console_write(" crc=");
  console_write_hex32(g_app.blob_crc);
  console_write(" size=");
  console_write_u32(g_app.blob_size);
  console_write("\n");
  app::Platform platform;
  platform.context = nullptr;
  platform.read = uart_read_some;
  platform.write = uart_write_all;
  platform.now_ms = now_ms;
  platform.work_counts = work_counts;
  platform.work_clock_hz = kSystemClockHz;
  app::app_run(&g_app, platform);
  return kExitFail;  // the UART stream never ends
}
