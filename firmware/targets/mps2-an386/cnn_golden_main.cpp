// gpsplace_cnn_golden.elf: the CNN golden test (tests/cnn/target/cnn_golden_check.hpp) on the
// Cortex-M4F — float runtime output against the host runtime's bits, int8 output against the
// host integer reference — reported over semihosting; exit code 0 when every check passes.
#include "cnn_golden_check.hpp"
#include "console.hpp"
#include "semihosting.hpp"

namespace {

void log_line(const char* line) {
  gpsplace::board::console_write(line);
  gpsplace::board::console_write("\n");
}

}  // namespace

extern "C" int firmware_main() {
  const gpsplace::CnnGoldenResult r = gpsplace::cnn_golden_run(log_line);
  gpsplace::board::console_write("cnn golden: checks=");
  gpsplace::board::console_write_u32(r.checks);
  gpsplace::board::console_write(" failures=");
  gpsplace::board::console_write_u32(r.failures);
  gpsplace::board::console_write(r.failures == 0 && r.checks > 0 ? "\nCNN GOLDEN PASSED\n" : "\nCNN GOLDEN FAILED\n");
  gpsplace::board::semihost_exit(r.failures == 0 && r.checks > 0 ? 0 : 1);
}
