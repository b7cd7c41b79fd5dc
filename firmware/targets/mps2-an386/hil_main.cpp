// HIL controller image: the controller application (firmware/app) on UART0, the blob placed
// at kBlobAddress by `-device loader`. Runs until QEMU is stopped. Prints one line over
// semihosting at boot: "hil: blob=<status> crc=<8 hex> size=<n>".
//
// Clocks: SysTick runs free at the 25 MHz system clock (24-bit, counting down) and is extended
// in software to 64 bits on every read; the main loop reads it continuously, far more often than
// its 0.67 s wrap. The watchdog tick is that count in ms; the work clock is the raw count
// (under `-icount shift=0` one count is 40 instructions).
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
