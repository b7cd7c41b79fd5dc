// gpsplace_cnn_golden.elf: the CNN golden test (tests/cnn/target/cnn_golden_check.hpp) on the
// Cortex-M4F — float runtime output against the host runtime's bits, int8 output against the
// host integer reference — and the int8 kernel check (cnn_kernel_check.hpp: the DSP kernels on
// odd sizes and extremes against a naive reference), reported over semihosting; exit code 0
// when every check of both passes.
#include "cnn_golden_check.hpp"
#include "cnn_kernel_check.hpp"
#include "console.hpp"
#include "semihosting.hpp"

namespace {

void log_line(const char* line) {
  gpsplace::board::console_write(line);
  gpsplace::board::console_write("\n");
}

void report(const char* name, uint32_t checks, uint32_t failures) {
  gpsplace::board::console_write(name);
  gpsplace::board::console_write(": checks=");
  gpsplace::board::console_write_u32(checks);
  gpsplace::board::console_write(" failures=");
  gpsplace::board::console_write_u32(failures);
  gpsplace::board::console_write("\n");
}

}  // namespace

extern "C" int firmware_main() {
  const gpsplace::CnnGoldenResult g = gpsplace::cnn_golden_run(log_line);
  const gpsplace::CnnKernelCheckResult k = gpsplace::cnn_kernel_check_run(log_line);
  report("cnn golden", g.checks, g.failures);
  report("cnn kernel check", k.checks, k.failures);
  const bool ok = g.failures == 0 && g.checks > 0 && k.failures == 0 && k.checks > 0;
  gpsplace::board::console_write(ok ? "CNN GOLDEN PASSED\n" : "CNN GOLDEN FAILED\n");
  gpsplace::board::semihost_exit(ok ? 0 : 1);
}
