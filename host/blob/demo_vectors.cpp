// Demo inputs (demo_vectors.hpp).
#include "demo_vectors.hpp"

#include <cmath>
#include <cstring>

#include "gpsplace/blob.hpp"
#include "gpsplace/replay.hpp"
#include "gpsplace/rng.hpp"

namespace gpsplace::host {
namespace {

double uniform(Rng* rng, double lo, double hi) { return lo + (hi - lo) * rng_uniform(rng); }

void append_u32(std::vector<uint8_t>* out, uint32_t v) {
  const size_t at = out->size();
  out->resize(at + 4);
  write_u32_le(out->data() + at, v);
}

void append_float(std::vector<uint8_t>* out, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  append_u32(out, bits);
}

}  // namespace

BlobSpec demo_blob_spec(uint64_t seed, uint32_t joints, uint32_t points) {
  const uint32_t m = 4, horizon = 20, du = joints, dx = 2 * joints + 6 * points;
  Rng rng;
  rng_seed(&rng, seed);
  BlobSpec spec;
  spec.tvlg.resize(m, horizon, dx, du);
  std::vector<double> gain(du * dx), offset(du), chol(du * du);
  for (uint32_t c = 0; c < m; ++c) {
    for (uint32_t t = 0; t < horizon; ++t) {
      for (double& g : gain) g = uniform(&rng, -0.02, 0.02);
      for (double& o : offset) o = uniform(&rng, -0.01, 0.01);
      for (uint32_t i = 0; i < du; ++i) {
        for (uint32_t l = 0; l < du; ++l) {
          chol[i * du + l] = l < i ? uniform(&rng, -0.004, 0.004) : (l == i ? uniform(&rng, 0.005, 0.02) : 0.0);
        }
      }
      spec.tvlg.set_step(c, t, gain.data(), offset.data(), chol.data());
    }
  }
  const double two_pi = 6.283185307179586;
  spec.safety.lower.assign(joints, -two_pi);
  spec.safety.upper.assign(joints, two_pi);
  spec.safety.max_increment.assign(joints, 0.05);
  spec.layout.joints = joints;
  for (uint32_t p = 0; p < points; ++p) {
    spec.layout.point_offsets.push_back(p == 1 ? 0.05 : 0.0);
    spec.layout.point_offsets.push_back(p == 2 ? 0.05 : 0.0);
    spec.layout.point_offsets.push_back(0.15);
  }
  for (uint32_t c = 0; c < m; ++c) {
    ConditionSpec cond;
    for (uint32_t p = 0; p < points; ++p) {
      cond.target_points.push_back(0.6 + 0.05 * c + spec.layout.point_offsets[3 * p]);
      cond.target_points.push_back(-0.2 + 0.1 * c + spec.layout.point_offsets[3 * p + 1]);
      cond.target_points.push_back(0.3);
    }
    cond.target_attitude_z = 0.25 * c;
    spec.conditions.push_back(cond);
  }
  return spec;
}

std::vector<uint8_t> demo_replay_input(uint32_t conditions, uint32_t horizon, uint32_t joints, uint64_t seed) {
  Rng rng;
  rng_seed(&rng, seed);
  struct Episode {
    uint32_t condition, flags, frames;
    int corrupt_frame;  // -1: none
    int corruption;     // 0: NaN in qd, 1: joint beyond its limit
  };
  std::vector<Episode> episodes;
  for (uint32_t c = 0; c < conditions; ++c) {
    episodes.push_back({c, 0, horizon, -1, 0});
    episodes.push_back({c, kReplayFlagNoise, horizon, -1, 0});
  }
  episodes.push_back({0, kReplayFlagNoise, horizon, 4, 0});
  episodes.push_back({conditions - 1, kReplayFlagNoise, horizon, 2, 1});

  std::vector<uint8_t> out;
  append_u32(&out, kReplayMagic);
  append_u32(&out, kReplayVersion);
  append_u32(&out, 0);  // total size, patched below
  append_u32(&out, static_cast<uint32_t>(episodes.size()));
  append_u32(&out, joints);
  for (int r = 0; r < 3; ++r) append_u32(&out, 0);
  for (size_t e = 0; e < episodes.size(); ++e) {
    const Episode& ep = episodes[e];
    const uint64_t episode_seed = seed * 1000 + e;
    append_u32(&out, ep.condition);
    append_u32(&out, ep.flags);
    append_u32(&out, ep.frames);
    append_u32(&out, 0);
    append_u32(&out, static_cast<uint32_t>(episode_seed));
    append_u32(&out, static_cast<uint32_t>(episode_seed >> 32));
    append_u32(&out, 0);
    append_u32(&out, 0);
    // A smooth joint trajectory with flange data of matching magnitude.
    std::vector<double> q(joints);
    for (double& v : q) v = uniform(&rng, -1.5, 1.5);
    for (uint32_t k = 0; k < ep.frames; ++k) {
      std::vector<float> qd(joints);
      for (uint32_t i = 0; i < joints; ++i) {
        qd[i] = static_cast<float>(uniform(&rng, -0.8, 0.8));
        q[i] += 0.1 * qd[i];
      }
      std::vector<float> qf(q.begin(), q.end());
      if (static_cast<int>(k) == ep.corrupt_frame) {
        if (ep.corruption == 0) qd[1] = std::nanf("");
        else qf[2] = 7.0f;  // beyond +2pi + margin
      }
      for (float v : qf) append_float(&out, v);
      for (float v : qd) append_float(&out, v);
      const double yaw = uniform(&rng, -3.14, 3.14), cy = std::cos(yaw), sy = std::sin(yaw);
      const float rot[9] = {static_cast<float>(cy), static_cast<float>(-sy), 0.0f,
                            static_cast<float>(sy), static_cast<float>(cy), 0.0f, 0.0f, 0.0f, 1.0f};
      for (int a = 0; a < 3; ++a) append_float(&out, static_cast<float>(uniform(&rng, -0.9, 0.9)));
      for (float v : rot) append_float(&out, v);
      for (int a = 0; a < 3; ++a) append_float(&out, static_cast<float>(uniform(&rng, -0.3, 0.3)));
      for (int a = 0; a < 3; ++a) append_float(&out, static_cast<float>(uniform(&rng, -0.6, 0.6)));
    }
  }
  write_u32_le(out.data() + 8, static_cast<uint32_t>(out.size()));
  return out;
}

}  // namespace gpsplace::host
