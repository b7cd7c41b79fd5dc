#pragma once
// A minimal check framework for the runtime tests that run both on the host (wrapped in
// GoogleTest, test_portable.cpp) and on the Cortex-M4F (target/test_main.cpp): no heap, no
// exceptions, no stdio. A failed check reports through report_failure (provided by each
// runner) and returns from the test function.
#include <stdint.h>

#include "gpsplace/status.hpp"

namespace gpsplace::testing {

void report_failure(const char* file, int line, const char* what);

struct TestCase {
  const char* name;
  void (*run)();
};

extern const TestCase kPortableTests[];
extern const uint32_t kPortableTestCount;

inline double abs_double(double v) { return v < 0 ? -v : v; }

}  // namespace gpsplace::testing

#define GP_CHECK(condition)                                                      \
  do {                                                                           \
    if (!(condition)) {                                                          \
      ::gpsplace::testing::report_failure(__FILE__, __LINE__, #condition);       \
      return;                                                                    \
    }                                                                            \
  } while (0)

#define GP_CHECK_STATUS(expression, expected)                                    \
  do {                                                                           \
    const ::gpsplace::Status gp_status_ = (expression);                          \
    if (gp_status_ != (expected)) {                                              \
      ::gpsplace::testing::report_failure(__FILE__, __LINE__,                    \
                                          ::gpsplace::status_name(gp_status_));  \
      return;                                                                    \
    }                                                                            \
  } while (0)

#define GP_CHECK_NEAR(a, b, tolerance) \
  GP_CHECK(::gpsplace::testing::abs_double(static_cast<double>(a) - static_cast<double>(b)) <= (tolerance))
