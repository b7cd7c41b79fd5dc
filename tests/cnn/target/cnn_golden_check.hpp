#pragma once
// The CNN golden test in a form every target can run (host ctest and the Cortex-M4F test image
// under QEMU): runtime code only, no heap, no exceptions. The vectors come from the generated
// header cnn_golden_vectors.hpp (written by cnn_golden_gen from libtorch and the host integer
// reference).
#include <stdint.h>

namespace gpsplace {

struct CnnGoldenResult {
  uint32_t checks;    // comparisons made
  uint32_t failures;  // comparisons that failed
};

// Runs every golden case; `log` (may be null) receives one line per failure and a summary.
CnnGoldenResult cnn_golden_run(void (*log)(const char* line));

}  // namespace gpsplace
