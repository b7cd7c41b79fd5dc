// The table of portable test cases (cases.hpp).
#include "cases.hpp"
#include "check.hpp"

namespace gpsplace::testing {

#define GPSPLACE_TEST_ROW(name) {#name, name},
const TestCase kPortableTests[] = {GPSPLACE_PORTABLE_TESTS(GPSPLACE_TEST_ROW)};
#undef GPSPLACE_TEST_ROW
const uint32_t kPortableTestCount = sizeof kPortableTests / sizeof kPortableTests[0];

}  // namespace gpsplace::testing
