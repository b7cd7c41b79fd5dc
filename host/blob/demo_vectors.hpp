#pragma once
// Deterministic demo inputs: a stable random TVLG controller with UR10 dimensions and a replay
// input of golden sensor frames for it. Values come from the runtime's RNG (bit-stable on
// every platform), so the same seed gives the same files everywhere.
#include <cstdint>
#include <vector>

#include "blob_writer.hpp"

namespace gpsplace::host {

// M = 4 conditions, T = 20, n = 6 joints (UR10 limits +-2pi, max increment 0.05 rad),
// P = 3 object points: dX = 30, dU = 6. `joints`/`points` override the dimensions for tests.
BlobSpec demo_blob_spec(uint64_t seed, uint32_t joints = 6, uint32_t points = 3);

// Replay input (replay.hpp) for a blob with these dimensions: for every condition one
// noiseless and one noisy episode of T frames, then an episode whose 5th frame carries a NaN
// and one whose 3rd frame has a joint beyond its limit (both must fault and hold).
std::vector<uint8_t> demo_replay_input(uint32_t conditions, uint32_t horizon, uint32_t joints, uint64_t seed);

}  // namespace gpsplace::host
