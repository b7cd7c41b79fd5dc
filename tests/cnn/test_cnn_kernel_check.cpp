// Runs the target-portable int8 kernel check (target/cnn_kernel_check.cpp) on the host. Built
// twice: against the portable kernels (the host runtime) and against the DSP kernels over the C
// model of the DSP instructions (gpsplace_cnn_kernels_s8_dsp_model), so that the DSP source also
// runs under the host's sanitizers; the Cortex-M4F runs the same check in the CNN golden image.
#include <gtest/gtest.h>

#include <cstdio>

#include "cnn_kernel_check.hpp"

namespace {

void print_line(const char* line) { std::printf("%s\n", line); }

TEST(CnnKernelCheck, EveryCaseMatchesTheNaiveReference) {
  const gpsplace::CnnKernelCheckResult r = gpsplace::cnn_kernel_check_run(print_line);
  EXPECT_GT(r.checks, 400u);
  EXPECT_EQ(r.failures, 0u);
}

}  // namespace
