#pragma once
// The int8 kernel suite in a form every target runs: the kernel set a build compiles (portable C
// on the host, the DSP-extension kernels on the Cortex-M4F; cnn_kernels.hpp) against a naive
// integer reference written in the check, on odd sizes — channel counts and widths that are not
// multiples of 2 or 4, single rows and columns, tails — and on the extremes the section validator
// admits (zero points -128 and 127, weights +-127, shifts 0 and -31, multipliers 2^30 and
// 2^31 - 1, biases at the int32 accumulator bound). Outputs and the conv's scratch are framed by
// guard bytes that must survive. Runtime code only: no heap, no exceptions, static buffers.
// Run on the host (ctest cnn: portable kernels and the DSP kernels over their C instruction model)
// and on the target by the CNN golden image (ctest cnn.target.golden).
#include <stdint.h>

namespace gpsplace {

struct CnnKernelCheckResult {
  uint32_t checks;    // cases compared
  uint32_t failures;  // cases that differed or wrote outside their buffers
};

// Runs every case; `log` (may be null) receives one line per failure and a summary.
CnnKernelCheckResult cnn_kernel_check_run(void (*log)(const char* line));

}  // namespace gpsplace
