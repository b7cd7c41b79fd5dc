#pragma once
// Compile-time capacities of the runtime. The loader rejects a blob whose dimensions exceed
// them (Status::kDimensionTooLarge), so that every loop in the executor has a static bound and
// every fixed-size array (SensorFrame, loop setpoint) is large enough.
#include <stddef.h>
#include <stdint.h>

namespace gpsplace {

constexpr uint32_t kMaxJoints = 8;        // n; dU == n
constexpr uint32_t kMaxPoints = 8;        // P, object points in the state
constexpr uint32_t kMaxStateDim = 2 * kMaxJoints + 6 * kMaxPoints;  // dX = 2n + 6P
constexpr uint32_t kMaxActionDim = kMaxJoints;
constexpr uint32_t kMaxConditions = 32;   // M
constexpr uint32_t kMaxHorizon = 1000;    // T, control steps per episode
constexpr uint32_t kMaxSections = 16;
constexpr uint32_t kMaxBlobBytes = 64u * 1024u * 1024u;

}  // namespace gpsplace
