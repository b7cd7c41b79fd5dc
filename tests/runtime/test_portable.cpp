// The portable runtime test suite (portable/cases.hpp) on the host, one GoogleTest per case.
// The same cases run on the Cortex-M4F in QEMU (ctest runtime_target_tests).
#include <gtest/gtest.h>

#include "portable/check.hpp"

namespace gpsplace::testing {

void report_failure(const char* file, int line, const char* what) {
  ADD_FAILURE_AT(file, line) << what;
}

namespace {

class PortableCase : public ::testing::TestWithParam<uint32_t> {};

TEST_P(PortableCase, Passes) { kPortableTests[GetParam()].run(); }

INSTANTIATE_TEST_SUITE_P(Runtime, PortableCase, ::testing::Range<uint32_t>(0, kPortableTestCount),
                         [](const ::testing::TestParamInfo<uint32_t>& info) {
                           return std::string(kPortableTests[info.param].name);
                         });

}  // namespace
}  // namespace gpsplace::testing
