#pragma once
// Deterministic test models and sensor frames built without a heap, for host and target tests
// and the target benchmark. Values are drawn from the runtime's own RNG with fixed seeds, so a
// fixture is the same on every build.
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/blob_encoder.hpp"
#include "gpsplace/rng.hpp"
#include "gpsplace/state.hpp"

namespace gpsplace::testing {

struct FixtureDims {
  uint32_t conditions;  // M
  uint32_t horizon;     // T
  uint32_t joints;      // n = dU
  uint32_t points;      // P; dX = 2n + 6P
};

constexpr FixtureDims kUr10Dims = {4, 20, 6, 3};  // dX = 30, dU = 6

constexpr size_t kFixtureMaxStepFloats = 20000;
constexpr size_t kFixtureMaxBlobBytes = 4 * kFixtureMaxStepFloats + 4096;

// Storage the BlobContents of a fixture points into (static in tests: too big for a stack).
struct Fixture {
  FixtureDims dims;
  float steps[kFixtureMaxStepFloats];
  float lower[8], upper[8], max_increment[8];
  float point_offsets[3 * 8];
  float records[32 * 25];
  BlobContents contents;
};

// Fills `fixture` with a random controller: K entries in [-0.02, 0.02], k in [-0.01, 0.01],
// L_t lower triangular with diagonal in [0.01, 0.03] and off-diagonal in [-0.005, 0.005];
// joint limits [-3, 3] rad, max increment 0.05 rad; P points 0.1 m below the flange.
// Returns false when the dimensions do not fit the storage.
bool make_fixture(const FixtureDims& dims, uint64_t seed, Fixture* fixture);

// Encodes the fixture's contents into `buffer`; returns the blob size (0 on failure).
size_t encode_fixture(const Fixture& fixture, uint8_t* buffer, size_t capacity);

// A plausible sensor frame: q in [-1, 1] rad, qd in [-0.5, 0.5] rad/s, a random rotation
// (normalised quaternion), position within 1 m, velocities within 0.5 m/s and 1 rad/s.
void make_frame(Rng* rng, uint32_t joints, SensorFrame* frame);

// Uniform in [lo, hi).
inline float uniform_in(Rng* rng, float lo, float hi) { return lo + (hi - lo) * rng_uniform(rng); }

}  // namespace gpsplace::testing
