#pragma once
// Sensor frames and the controller state x_t built from them (layout in blob.hpp).
#include <stdint.h>

#include "gpsplace/blob_view.hpp"
#include "gpsplace/limits.hpp"

namespace gpsplace {

// One sample of the arm's sensors, everything in the base frame. Entries of q/qd beyond the
// number of joints are ignored.
struct SensorFrame {
  float q[kMaxJoints];                // joint angles, rad
  float qd[kMaxJoints];               // joint velocities, rad/s
  float flange_position[3];           // p, m
  float flange_rotation[9];           // R, base <- flange, row-major
  float flange_velocity[3];           // v, m/s
  float flange_angular_velocity[3];   // w, rad/s
};

// x = [q (n), qd (n), p_i = R o_i + p (3P), v_i = v + w x (R o_i) (3P)] for the P point offsets
// o_i of the layout (rigid-body velocity of a point fixed to the flange). `x` holds
// layout.state_dim floats. Every product is accumulated left to right (R row times o, then
// + p), the order the bit-identity tests rely on.
void build_state(const StateLayoutView& layout, const SensorFrame& frame, float* x);

}  // namespace gpsplace
