// Runs the portable runtime test suite on the Cortex-M4F and reports through semihosting:
// one line per case, a summary, and the exit code kExitPass only if every case passed.
#include "console.hpp"
#include "portable/check.hpp"
#include "semihosting.hpp"

namespace {

uint32_t g_case_failures = 0;

}  // namespace

namespace gpsplace::testing {

void report_failure(const char* file, int line, const char* what) {
  using namespace gpsplace::board;
  console_write("  FAILED ");
  console_write(file);
  console_write(":");
  console_write_u32(static_cast<uint32_t>(line));
  console_write(": ");
  console_write(what);
  console_write("\n");
  ++g_case_failures;
}

}  // namespace gpsplace::testing

extern "C" int firmware_main() {
  using namespace gpsplace::board;
  using gpsplace::testing::kPortableTestCount;
  using gpsplace::testing::kPortableTests;
  uint32_t failed = 0;
  for (uint32_t i = 0; i < kPortableTestCount; ++i) {
    g_case_failures = 0;
    kPortableTests[i].run();
    console_write(g_case_failures == 0 ? "[  PASS  ] " : "[  FAIL  ] ");
    console_write(kPortableTests[i].name);
    console_write("\n");
    if (g_case_failures != 0) ++failed;
  }
  console_write(failed == 0 ? "ALL PASSED " : "FAILURES ");
  console_write_u32(kPortableTestCount - failed);
  console_write("/");
  console_write_u32(kPortableTestCount);
  console_write("\n");
  return failed == 0 ? kExitPass : kExitFail;
}
