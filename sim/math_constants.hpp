#pragma once
// Mathematical constants shared by the simulator's files.
namespace gpsplace::sim {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace gpsplace::sim
