#pragma once
// Valid inputs for the fuzz seed corpora and the crafted bad-input suite: small parameter blobs
// (TVLG, safety, layout, metadata; optionally the two CNN sections, float32 or int8), assembled
// from explicit section lists so that tests can also lay out sections wrongly on purpose.
// Header-only; needs host/blob/blob_writer.cpp and, for the CNN sections, the host CNN
// exporter (host/cnn/cnn_export.cpp, cnn_quantise.cpp and their references).
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "blob_writer.hpp"
#include "cnn/cnn_architecture.hpp"
#include "cnn/cnn_export.hpp"
#include "cnn/cnn_float_weights.hpp"
#include "cnn/cnn_quantise.hpp"
#include "cnn/observation_normalisation.hpp"
#include "gpsplace/blob.hpp"
#include "gpsplace/crc32.hpp"

namespace gpsplace::fuzzinput {

using Section = std::pair<uint32_t, std::vector<uint8_t>>;  // {type, payload}

// A stable random TVLG blob spec: M conditions, T steps, n joints, P points (dX = 2n + 6P).
inline host::BlobSpec small_spec(uint32_t m, uint32_t horizon, uint32_t joints, uint32_t points,
                                 uint64_t seed, bool metadata = true) {
  const uint32_t du = joints, dx = 2 * joints + 6 * points;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> gain(-0.05, 0.05), diag(0.005, 0.02), low(-0.004, 0.004);
  host::BlobSpec spec;
  spec.tvlg.resize(m, horizon, dx, du);
  std::vector<double> K(du * dx), k(du), L(du * du);
  for (uint32_t c = 0; c < m; ++c) {
    for (uint32_t t = 0; t < horizon; ++t) {
      for (double& g : K) g = gain(rng);
      for (double& o : k) o = 0.2 * gain(rng);
      for (uint32_t i = 0; i < du; ++i)
        for (uint32_t l = 0; l < du; ++l) L[i * du + l] = l < i ? low(rng) : (l == i ? diag(rng) : 0.0);
      spec.tvlg.set_step(c, t, K.data(), k.data(), L.data());
    }
  }
  for (uint32_t i = 0; i < joints; ++i) {
    spec.safety.lower.push_back(-3.0 - 0.1 * i);
    spec.safety.upper.push_back(3.0 + 0.1 * i);
    spec.safety.max_increment.push_back(0.05 + 0.01 * i);
  }
  spec.layout.joints = joints;
  for (uint32_t p = 0; p < points; ++p) {
    spec.layout.point_offsets.push_back(0.01 * p);
    spec.layout.point_offsets.push_back(-0.02 * p);
    spec.layout.point_offsets.push_back(0.15);
  }
  if (metadata) {
    for (uint32_t c = 0; c < m; ++c) {
      host::ConditionSpec cond;
      for (uint32_t e = 0; e < 3 * points; ++e) cond.target_points.push_back(0.5 - 0.1 * c + 0.01 * e);
      cond.target_attitude_z = 0.1 * c;
      spec.conditions.push_back(cond);
    }
  }
  return spec;
}

// The sections of a blob, in table order, as {type, payload}.
inline std::vector<Section> split_sections(const std::vector<uint8_t>& blob) {
  std::vector<Section> out;
  if (blob.size() < kBlobHeaderSize) throw std::invalid_argument("split_sections: short blob");
  const uint32_t count = read_u32_le(blob.data() + header_offset::kSectionCount);
  for (uint32_t i = 0; i < count; ++i) {
    const uint8_t* e = blob.data() + section_entry_offset(i);
    const uint32_t type = read_u32_le(e + entry_offset::kType);
    const uint32_t offset = read_u32_le(e + entry_offset::kOffset);
    const uint32_t length = read_u32_le(e + entry_offset::kLength);
    if (static_cast<uint64_t>(offset) + length > blob.size()) {
      throw std::invalid_argument("split_sections: section outside the blob");
    }
    out.emplace_back(type, std::vector<uint8_t>(blob.begin() + offset, blob.begin() + offset + length));
  }
  return out;
}

// Recomputes the CRC over [8, min(total_size, size)).
inline void reseal(std::vector<uint8_t>* blob) {
  if (blob->size() < kBlobHeaderSize) return;
  uint32_t total = read_u32_le(blob->data() + header_offset::kTotalSize);
  if (total > blob->size()) total = static_cast<uint32_t>(blob->size());
  if (total < kBlobCrcStart) return;
  write_u32_le(blob->data() + header_offset::kCrc,
               crc32_update(0, blob->data() + kBlobCrcStart, total - kBlobCrcStart));
}

// A blob with exactly these sections, laid out in order after the table at 16-byte alignment,
// zero padding, header fields and CRC filled in. Does not judge the contents.
inline std::vector<uint8_t> assemble_blob(const std::vector<Section>& sections) {
  const uint32_t count = static_cast<uint32_t>(sections.size());
  uint32_t at = section_entry_offset(count);
  std::vector<uint32_t> offsets;
  for (const Section& s : sections) {
    at = (at + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment;
    offsets.push_back(at);
    at += static_cast<uint32_t>(s.second.size());
  }
  std::vector<uint8_t> blob(at, 0);
  write_u32_le(blob.data() + header_offset::kMagic, kBlobMagic);
  write_u16_le(blob.data() + header_offset::kVersion, kBlobFormatVersion);
  write_u16_le(blob.data() + header_offset::kHeaderSize, kBlobHeaderSize);
  write_u32_le(blob.data() + header_offset::kTotalSize, at);
  write_u32_le(blob.data() + header_offset::kSectionCount, count);
  for (uint32_t i = 0; i < count; ++i) {
    uint8_t* e = blob.data() + section_entry_offset(i);
    write_u32_le(e + entry_offset::kType, sections[i].first);
    write_u32_le(e + entry_offset::kOffset, offsets[i]);
    write_u32_le(e + entry_offset::kLength, static_cast<uint32_t>(sections[i].second.size()));
    if (!sections[i].second.empty()) {
      std::memcpy(blob.data() + offsets[i], sections[i].second.data(), sections[i].second.size());
    }
  }
  reseal(&blob);
  return blob;
}

// A small CNN architecture whose joint_dim and action_dim fit a blob with `joints` joints.
inline cnn::CnnArchitecture small_cnn_architecture(uint32_t joints, uint32_t side, bool pool2,
                                                   uint32_t fc1, uint32_t channels = 3,
                                                   bool soft_argmax = false) {
  cnn::CnnArchitecture a;
  a.soft_argmax = soft_argmax;
  a.image_height = side;
  a.image_width = side + 2;  // not square: catches swapped height and width
  a.image_channels = channels;
  a.conv1_channels = 4;
  a.conv2_channels = 3;
  a.pool_after_conv2 = pool2;
  a.fc1_outputs = fc1;
  a.joint_dim = 2 * joints;
  a.fc2_outputs = 5;
  a.action_dim = joints;
  return a;
}

inline std::vector<float> uniform_floats(size_t n, float scale, std::mt19937_64* rng) {
  std::uniform_real_distribution<float> u(-scale, scale);
  std::vector<float> v(n);
  for (float& x : v) x = u(*rng);
  return v;
}

inline cnn::CnnFloatWeights random_cnn_weights(const cnn::CnnArchitecture& a, uint64_t seed) {
  std::mt19937_64 rng(seed);
  const CnnDims d = a.dims();
  cnn::CnnFloatWeights w;
  w.architecture = a;
  w.conv1_weight = uniform_floats(cnn_conv1_weight_count(d), 0.3f, &rng);
  w.conv1_bias = uniform_floats(a.conv1_channels, 0.1f, &rng);
  w.conv2_weight = uniform_floats(cnn_conv2_weight_count(d), 0.3f, &rng);
  w.conv2_bias = uniform_floats(a.conv2_channels, 0.1f, &rng);
  if (a.soft_argmax) w.softmax_gain = {3.0f};
  if (a.fc1_outputs) {
    w.fc1_weight = uniform_floats(cnn_fc1_weight_count(d), 0.2f, &rng);
    w.fc1_bias = uniform_floats(a.fc1_outputs, 0.1f, &rng);
  }
  w.fc2_weight = uniform_floats(cnn_fc2_weight_count(d), 0.2f, &rng);
  w.fc2_bias = uniform_floats(a.fc2_outputs, 0.1f, &rng);
  w.fc3_weight = uniform_floats(cnn_fc3_weight_count(d), 0.2f, &rng);
  w.fc3_bias = uniform_floats(a.action_dim, 0.1f, &rng);
  return w;
}

// Calibration / test images: count x H x W x C bytes.
inline std::vector<uint8_t> random_images(const cnn::CnnArchitecture& a, size_t count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<uint8_t> images(count * a.image_bytes());
  for (uint8_t& b : images) b = static_cast<uint8_t>(byte(rng));
  return images;
}

// {cnn policy payload, observation normalisation payload}; int8 sections are quantised from
// random float weights calibrated on random observations (head_bits 16: with the 16-bit head).
inline std::pair<std::vector<uint8_t>, std::vector<uint8_t>> cnn_payloads(
    const cnn::CnnArchitecture& a, bool int8, uint64_t seed, uint32_t head_bits = 8) {
  const cnn::CnnFloatWeights w = random_cnn_weights(a, seed);
  cnn::ObservationNormalisation norm = cnn::identity_normalisation(a);
  for (size_t k = 0; k < norm.joint_std.size(); ++k) norm.joint_std[k] = 0.5f + 0.1f * static_cast<float>(k);
  for (size_t c = 0; c < norm.image_mean.size(); ++c) {
    norm.image_mean[c] = 0.5f;
    norm.image_std[c] = 0.25f;
  }
  std::vector<uint8_t> cnn_bytes;
  if (int8) {
    const size_t count = 8;
    const std::vector<uint8_t> images = random_images(a, count, seed + 1);
    std::mt19937_64 rng(seed + 2);
    const std::vector<float> joints = uniform_floats(count * a.joint_dim, 1.5f, &rng);
    cnn::CnnInt8Model model;
    std::string error;
    cnn::QuantisationOptions options;
    options.head_bits = head_bits;
    if (!cnn::quantise_cnn(w, norm, images.data(), joints.data(), count, &model, &error, options)) {
      throw std::runtime_error("cnn_payloads: quantisation failed: " + error);
    }
    cnn_bytes = cnn::export_cnn_section_int8(model, &error);
    if (cnn_bytes.empty()) throw std::runtime_error("cnn_payloads: int8 export failed: " + error);
  } else {
    cnn_bytes = cnn::export_cnn_section_float32(w);
    if (cnn_bytes.empty()) throw std::runtime_error("cnn_payloads: float export failed");
  }
  return {cnn_bytes, cnn::export_observation_normalisation_section(norm)};
}

// A valid UR10-shaped blob whose controller overflows on the target: joints 0 and 1 have limits
// around +1.5e38 and -1.5e38 rad (finite, accepted), and row 0 of every K has K_00 = K_01 = 3, so
// at an arm in the middle of its limits u_0 = k_0 + (+Inf) + (-Inf) = NaN. Before the runtime
// refused non-finite actions, the loop turned that into a NaN setpoint.
inline host::BlobSpec overflowing_gains_spec() {
  host::BlobSpec spec = small_spec(1, 2, 6, 3, 11);
  spec.safety.lower[0] = 1e38;
  spec.safety.upper[0] = 2e38;
  spec.safety.lower[1] = -2e38;
  spec.safety.upper[1] = -1e38;
  const uint32_t dx = spec.tvlg.state_dim;
  for (uint32_t b = 0; b < spec.tvlg.conditions * spec.tvlg.horizon; ++b) {
    spec.tvlg.K[b * 6 * dx + 0] = 3.0;  // row 0, column 0 (row-major)
    spec.tvlg.K[b * 6 * dx + 1] = 3.0;  // row 0, column 1
  }
  return spec;
}

// A controller blob (small_spec) with the two CNN sections appended.
inline std::vector<uint8_t> cnn_blob(uint32_t joints, uint32_t points, const cnn::CnnArchitecture& a,
                                     bool int8, uint64_t seed, uint32_t head_bits = 8) {
  std::vector<Section> sections = split_sections(host::write_blob(small_spec(2, 3, joints, points, seed)));
  auto payloads = cnn_payloads(a, int8, seed, head_bits);
  sections.emplace_back(kSectionCnnPolicy, std::move(payloads.first));
  sections.emplace_back(kSectionObservationNormalisation, std::move(payloads.second));
  return assemble_blob(sections);
}

}  // namespace gpsplace::fuzzinput
