// build_state (state.hpp).
#include "gpsplace/state.hpp"

namespace gpsplace {

void build_state(const StateLayoutView& layout, const SensorFrame& frame, float* x) {
  const uint32_t n = layout.joints, points = layout.points;
  for (uint32_t i = 0; i < n; ++i) {
    x[i] = frame.q[i];
    x[n + i] = frame.qd[i];
  }
  const float* rot = frame.flange_rotation;
  const float* w = frame.flange_angular_velocity;
  float* pos = x + 2 * n;
  float* vel = pos + 3 * points;
  for (uint32_t p = 0; p < points; ++p) {
    const float* o = layout.point_offsets + 3 * p;
    // r = R o, the point's offset from the flange origin in base coordinates (m).
    float r[3];
    for (int a = 0; a < 3; ++a) {
      r[a] = rot[3 * a] * o[0] + rot[3 * a + 1] * o[1] + rot[3 * a + 2] * o[2];
    }
    for (int a = 0; a < 3; ++a) pos[3 * p + a] = r[a] + frame.flange_position[a];
    // v_i = v + w x r (m/s).
    vel[3 * p + 0] = frame.flange_velocity[0] + (w[1] * r[2] - w[2] * r[1]);
    vel[3 * p + 1] = frame.flange_velocity[1] + (w[2] * r[0] - w[0] * r[2]);
    vel[3 * p + 2] = frame.flange_velocity[2] + (w[0] * r[1] - w[1] * r[0]);
  }
}

}  // namespace gpsplace
