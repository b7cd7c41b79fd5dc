// Fuzz findings stay fixed: every input in tests/fuzz/regressions/<kind>/ (reproducers of past
// crashes, committed as found) and a fresh set of generated seeds is replayed through the
// fuzz harnesses' own entry points, compiled here without libFuzzer. A harness aborts on a
// broken invariant, so a regression fails the test (and, in the sanitizer build, any
// out-of-bounds read is reported by ASan).
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_inputs.hpp"

extern "C" int replay_blob_loader(const uint8_t* data, size_t size);
extern "C" int replay_loop_sensor(const uint8_t* data, size_t size);
#ifdef GPSPLACE_HAVE_LINK
extern "C" int replay_link_decoder(const uint8_t* data, size_t size);
#endif

namespace gpsplace {
namespace {

namespace fs = std::filesystem;

std::vector<uint8_t> read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Replays every file of tests/fuzz/regressions/<kind>; returns how many.
int replay_dir(const std::string& kind, int (*entry)(const uint8_t*, size_t)) {
  const fs::path dir = fs::path(GPSPLACE_SOURCE_DIR) / "tests/fuzz/regressions" / kind;
  int n = 0;
  if (!fs::exists(dir)) return 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::vector<uint8_t> bytes = read_file(e.path());
    SCOPED_TRACE(e.path().string());
    entry(bytes.data(), bytes.size());
    ++n;
  }
  return n;
}

TEST(FuzzRegressions, BlobInputs) {
  // overflowing_gains_ur10.blob (fuzzinput::overflowing_gains_spec): finite gains and limits
  // that make K x = Inf - Inf at the middle of the limits; the loop's setpoint was NaN.
  EXPECT_GE(replay_dir("blob", replay_blob_loader), 2);
  // Valid blobs of every shape the seed corpus has, and their one-byte mutations near the front.
  const std::vector<std::vector<uint8_t>> blobs = {
      host::write_blob(fuzzinput::small_spec(1, 1, 1, 0, 1)),
      host::write_blob(fuzzinput::small_spec(2, 3, 2, 1, 2)),
      fuzzinput::cnn_blob(2, 1, fuzzinput::small_cnn_architecture(2, 6, false, 4, 3), false, 3),
      fuzzinput::cnn_blob(2, 1, fuzzinput::small_cnn_architecture(2, 6, false, 4, 3), true, 4),
  };
  for (const auto& b : blobs) {
    replay_blob_loader(b.data(), b.size());
    for (size_t at = 0; at < 128 && at < b.size(); ++at) {
      std::vector<uint8_t> m = b;
      m[at] ^= 0x41;
      fuzzinput::reseal(&m);
      replay_blob_loader(m.data(), m.size());
    }
  }
}

TEST(FuzzRegressions, LoopSensorInputs) {
  // nonfinite_state_from_finite_frame.bin: flange rotation entries of 1e20..5e32 (finite)
  // overflowed in build_state and reached the controller as a NaN state: a NaN setpoint.
  EXPECT_GE(replay_dir("loop", replay_loop_sensor), 1);
}

#ifdef GPSPLACE_HAVE_LINK
TEST(FuzzRegressions, LinkInputs) {
  // status_payload_68_bytes.bin: the kStatus payload is 68 bytes (4 + 12*4 + 4 + 4 + 8) but was
  // declared 64: the reader read 4 bytes past the payload and the writer's CRC overwrote the
  // last counter.
  EXPECT_GE(replay_dir("link", replay_link_decoder), 1);
}
#endif

}  // namespace
}  // namespace gpsplace
