// Test fixtures (fixtures.hpp).
#include "fixtures.hpp"

#include <math.h>
#include <string.h>

#include "gpsplace/blob.hpp"

namespace gpsplace::testing {

bool make_fixture(const FixtureDims& dims, uint64_t seed, Fixture* f) {
  const uint32_t n = dims.joints, du = n, dx = 2 * n + 6 * dims.points;
  const size_t step_floats = tvlg_step_floats(dx, du);
  const size_t total = static_cast<size_t>(dims.conditions) * dims.horizon * step_floats;
  if (n == 0 || n > 8 || dims.points > 8 || dims.conditions > 32 || total > kFixtureMaxStepFloats) {
    return false;
  }
  memset(f, 0, sizeof *f);
  f->dims = dims;
  Rng rng;
  rng_seed(&rng, seed);
  for (size_t b = 0; b < static_cast<size_t>(dims.conditions) * dims.horizon; ++b) {
    float* block = f->steps + b * step_floats;
    for (uint32_t e = 0; e < du * dx; ++e) block[e] = uniform_in(&rng, -0.02f, 0.02f);
    for (uint32_t i = 0; i < du; ++i) block[du * dx + i] = uniform_in(&rng, -0.01f, 0.01f);
    float* chol = block + du * dx + du;
    for (uint32_t i = 0; i < du; ++i) {
      for (uint32_t l = 0; l < i; ++l) chol[i * du + l] = uniform_in(&rng, -0.005f, 0.005f);
      chol[i * du + i] = uniform_in(&rng, 0.01f, 0.03f);
    }
  }
  for (uint32_t i = 0; i < n; ++i) {
    f->lower[i] = -3.0f;
    f->upper[i] = 3.0f;
    f->max_increment[i] = 0.05f;
  }
  for (uint32_t p = 0; p < dims.points; ++p) {
    f->point_offsets[3 * p + 0] = 0.02f * static_cast<float>(p);
    f->point_offsets[3 * p + 1] = -0.01f * static_cast<float>(p);
    f->point_offsets[3 * p + 2] = 0.1f;
  }
  const uint32_t record = 3 * dims.points + 1;
  for (uint32_t c = 0; c < dims.conditions; ++c) {
    for (uint32_t e = 0; e < record; ++e) f->records[c * record + e] = uniform_in(&rng, -0.8f, 0.8f);
  }
  BlobContents& c = f->contents;
  c.flags = 0;
  c.conditions = dims.conditions;
  c.horizon = dims.horizon;
  c.state_dim = dx;
  c.action_dim = du;
  c.tvlg_steps = f->steps;
  c.safety_joints = n;
  c.lower = f->lower;
  c.upper = f->upper;
  c.max_increment = f->max_increment;
  c.layout_joints = n;
  c.layout_points = dims.points;
  c.point_offsets = f->point_offsets;
  c.metadata_conditions = dims.conditions;
  c.metadata_points = dims.points;
  c.metadata_horizon = dims.horizon;
  c.condition_records = f->records;
  return true;
}

size_t encode_fixture(const Fixture& fixture, uint8_t* buffer, size_t capacity) {
  size_t written = 0;
  if (blob_encode(fixture.contents, buffer, capacity, &written) != Status::kOk) return 0;
  return written;
}

void make_frame(Rng* rng, uint32_t joints, SensorFrame* frame) {
  memset(frame, 0, sizeof *frame);
  for (uint32_t i = 0; i < joints; ++i) {
    frame->q[i] = uniform_in(rng, -1.0f, 1.0f);
    frame->qd[i] = uniform_in(rng, -0.5f, 0.5f);
  }
  float qw = uniform_in(rng, -1.0f, 1.0f), qx = uniform_in(rng, -1.0f, 1.0f);
  float qy = uniform_in(rng, -1.0f, 1.0f), qz = uniform_in(rng, -1.0f, 1.0f);
  const float norm = sqrtf(qw * qw + qx * qx + qy * qy + qz * qz) + 1e-6f;
  qw /= norm;
  qx /= norm;
  qy /= norm;
  qz /= norm;
  float* r = frame->flange_rotation;
  r[0] = 1 - 2 * (qy * qy + qz * qz);
  r[1] = 2 * (qx * qy - qz * qw);
  r[2] = 2 * (qx * qz + qy * qw);
  r[3] = 2 * (qx * qy + qz * qw);
  r[4] = 1 - 2 * (qx * qx + qz * qz);
  r[5] = 2 * (qy * qz - qx * qw);
  r[6] = 2 * (qx * qz - qy * qw);
  r[7] = 2 * (qy * qz + qx * qw);
  r[8] = 1 - 2 * (qx * qx + qy * qy);
  for (int a = 0; a < 3; ++a) {
    frame->flange_position[a] = uniform_in(rng, -1.0f, 1.0f);
    frame->flange_velocity[a] = uniform_in(rng, -0.5f, 0.5f);
    frame->flange_angular_velocity[a] = uniform_in(rng, -1.0f, 1.0f);
  }
}

}  // namespace gpsplace::testing
