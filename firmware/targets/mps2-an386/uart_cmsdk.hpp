#pragma once
// UART0 of the mps2-an386 (ARM CMSDK APB UART at 0x40004000), polled, no interrupts:
//   DATA 0x0 (read: received byte, clears RX full; write: byte to send)
//   STATE 0x4 (bit 0 TX buffer full, bit 1 RX buffer full, bits 2/3 TX/RX overrun, W1C)
//   CTRL 0x8 (bit 0 TX enable, bit 1 RX enable)
//   BAUDDIV 0x10 (PCLK / baud, >= 16)
//   INTSTATUS 0xC (bit 1 RX interrupt, write 1 to clear)
// The UART has one byte of receive buffer: the main loop must poll it faster than bytes arrive
// (under QEMU the character backend waits for the guest to read each byte, so none are lost).
// Its RX interrupt (NVIC IRQ 0 on mps2-an386) is enabled only as a wake-up source for WFI: the
// images run with PRIMASK set and never take it.
#include <stddef.h>
#include <stdint.h>

namespace gpsplace::board {

constexpr uint32_t kUart0Address = 0x40004000u;
constexpr uint32_t kUartBaud = 115200u;
constexpr uint32_t kUart0RxIrq = 0;  // NVIC line of UART0's receive interrupt

void uart_init();
// Copies the received byte, if any, into *byte; true when there was one.
bool uart_try_read(uint8_t* byte);
// Sends the bytes, waiting while the transmit buffer is full.
void uart_write(const uint8_t* bytes, size_t size);
// True when a received byte is waiting (without reading it).
bool uart_rx_ready();
// Clears the RX interrupt flag (the byte itself stays until read).
void uart_clear_rx_interrupt();
// Receive overruns seen (bytes lost because the buffer was not read in time), cleared on read.
bool uart_take_rx_overrun();

}  // namespace gpsplace::board
