// CMSDK APB UART0 driver (uart_cmsdk.hpp).
#include "uart_cmsdk.hpp"

#include "board.hpp"

namespace gpsplace::board {
namespace {

struct UartRegisters {
  volatile uint32_t data;
  volatile uint32_t state;
  volatile uint32_t ctrl;
  volatile uint32_t intstatus;
  volatile uint32_t bauddiv;
};

constexpr uint32_t kStateTxFull = 1u << 0;
constexpr uint32_t kStateRxFull = 1u << 1;
constexpr uint32_t kStateRxOverrun = 1u << 3;
constexpr uint32_t kCtrlTxEnable = 1u << 0;
constexpr uint32_t kCtrlRxEnable = 1u << 1;
constexpr uint32_t kCtrlRxInterruptEnable = 1u << 3;
constexpr uint32_t kIntRx = 1u << 1;

UartRegisters* uart0() { return reinterpret_cast<UartRegisters*>(kUart0Address); }

}  // namespace

void uart_init() {
  UartRegisters* u = uart0();
  u->ctrl = 0;
  u->bauddiv = kSystemClockHz / kUartBaud;  // 217 at 25 MHz
  u->state = kStateRxOverrun | (1u << 2);   // clear both overrun flags (write 1 to clear)
  u->intstatus = kIntRx;
  u->ctrl = kCtrlTxEnable | kCtrlRxEnable | kCtrlRxInterruptEnable;
}

bool uart_rx_ready() { return (uart0()->state & kStateRxFull) != 0; }

void uart_clear_rx_interrupt() { uart0()->intstatus = kIntRx; }

bool uart_try_read(uint8_t* byte) {
  UartRegisters* u = uart0();
  if ((u->state & kStateRxFull) == 0) return false;
  *byte = static_cast<uint8_t>(u->data);
  return true;
}

void uart_write(const uint8_t* bytes, size_t size) {
  UartRegisters* u = uart0();
  for (size_t i = 0; i < size; ++i) {
    while ((u->state & kStateTxFull) != 0) {
    }
    u->data = bytes[i];
  }
}

bool uart_take_rx_overrun() {
  UartRegisters* u = uart0();
  if ((u->state & kStateRxOverrun) == 0) return false;
  u->state = kStateRxOverrun;
  return true;
}

}  // namespace gpsplace::board
