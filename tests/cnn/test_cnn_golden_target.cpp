// Runs the target-portable CNN golden check (target/cnn_golden_check.cpp) on the host build;
// the Cortex-M4F test image runs the same function under QEMU.
#include <gtest/gtest.h>

#include <cstdio>

#include "cnn_golden_check.hpp"

namespace {

void print_line(const char* line) { std::printf("%s\n", line); }

TEST(CnnGoldenTarget, AllGoldenChecksPass) {
  const gpsplace::CnnGoldenResult r = gpsplace::cnn_golden_run(print_line);
  EXPECT_GT(r.checks, 10u);
  EXPECT_EQ(r.failures, 0u);
}

}  // namespace
