#pragma once
// Shared helpers of the CNN tests: deterministic random data and section loading.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "cnn/cnn_architecture.hpp"
#include "cnn/cnn_float_weights.hpp"
#include "cnn/observation_normalisation.hpp"
#include "gpsplace/cnn.hpp"

namespace gpsplace::cnn::test {

// A payload copied into 16-byte aligned storage (sections are 16-byte aligned in a blob).
class AlignedPayload {
 public:
  AlignedPayload() = default;
  explicit AlignedPayload(const std::vector<uint8_t>& bytes) { assign(bytes); }
  void assign(const std::vector<uint8_t>& bytes) {
    storage_.assign((bytes.size() + 15) / 16 + 1, Block{});
    size_ = static_cast<uint32_t>(bytes.size());
    if (!bytes.empty()) std::memcpy(data(), bytes.data(), bytes.size());
  }
  uint8_t* data() { return reinterpret_cast<uint8_t*>(storage_.data()); }
  const uint8_t* data() const { return reinterpret_cast<const uint8_t*>(storage_.data()); }
  uint32_t size() const { return size_; }

 private:
  struct alignas(16) Block {
    uint8_t b[16];
  };
  std::vector<Block> storage_;
  uint32_t size_ = 0;
};

inline std::vector<uint8_t> random_images(const CnnArchitecture& a, size_t count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<uint8_t> images(count * a.image_bytes());
  // Smooth blobs on a noisy background, so that conv features are not pure noise.
  for (size_t s = 0; s < count; ++s) {
    const double cx = byte(rng) / 255.0 * a.image_width, cy = byte(rng) / 255.0 * a.image_height;
    for (uint32_t y = 0; y < a.image_height; ++y)
      for (uint32_t x = 0; x < a.image_width; ++x)
        for (uint32_t c = 0; c < a.image_channels; ++c) {
          const double r2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
          const double blob = r2 < 0.04 * a.image_width * a.image_width ? 150.0 : 0.0;
          const int v = static_cast<int>(blob + 0.4 * byte(rng)) + static_cast<int>(c) * 20;
          images[((s * a.image_height + y) * a.image_width + x) * a.image_channels + c] =
              static_cast<uint8_t>(v > 255 ? 255 : v);
        }
  }
  return images;
}

inline std::vector<float> random_joints(const CnnArchitecture& a, size_t count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<float> j(count * a.joint_dim);
  for (size_t s = 0; s < count; ++s)
    for (uint32_t k = 0; k < a.joint_dim; ++k)
      j[s * a.joint_dim + k] = (k < a.joint_dim / 2 ? 0.8f : 0.3f) * n(rng) + 0.1f * k;
  return j;
}

// `count` random observations (images from `seed`, joints from seed + 1) and the per-channel
// normalisation fitted on them: the inputs of a network-versus-reference comparison.
struct RandomBatch {
  std::vector<uint8_t> images;
  std::vector<float> joints;
  ObservationNormalisation normalisation;
};
inline RandomBatch random_batch(const CnnArchitecture& a, size_t count, uint64_t seed) {
  RandomBatch b;
  b.images = random_images(a, count, seed);
  b.joints = random_joints(a, count, seed + 1);
  b.normalisation =
      fit_observation_normalisation(a, b.images.data(), b.joints.data(), count, ImageNormalisation::kPerChannel);
  return b;
}

// Max |a - b| over max |b|: the error relative to the output's magnitude.
inline double relative_error(const std::vector<float>& a, const std::vector<float>& b) {
  double err = 0.0, mag = 0.0;
  for (size_t k = 0; k < b.size(); ++k) {
    err = std::max(err, std::fabs(double(a[k]) - b[k]));
    mag = std::max(mag, std::fabs(double(b[k])));
  }
  return err / std::max(mag, 1e-12);
}

inline std::vector<float> random_vector(size_t n, float scale, std::mt19937_64* rng) {
  std::uniform_real_distribution<float> u(-scale, scale);
  std::vector<float> v(n);
  for (float& x : v) x = u(*rng);
  return v;
}

// Random float weights in PyTorch layouts (uniform with fan-in scaling, like PyTorch's init).
inline CnnFloatWeights random_weights(const CnnArchitecture& a, uint64_t seed) {
  std::mt19937_64 rng(seed);
  CnnFloatWeights w;
  w.architecture = a;
  const CnnDims d = a.dims();
  auto fan = [](double n) { return static_cast<float>(1.0 / std::sqrt(n)); };
  w.conv1_weight = random_vector(cnn_conv1_weight_count(d), fan(9.0 * a.image_channels), &rng);
  w.conv1_bias = random_vector(a.conv1_channels, fan(9.0 * a.image_channels), &rng);
  w.conv2_weight = random_vector(cnn_conv2_weight_count(d), fan(9.0 * a.conv1_channels), &rng);
  w.conv2_bias = random_vector(a.conv2_channels, fan(9.0 * a.conv1_channels), &rng);
  if (a.soft_argmax) w.softmax_gain = {2.5f};
  if (a.fc1_outputs) {
    w.fc1_weight = random_vector(cnn_fc1_weight_count(d), fan(a.flat_features()), &rng);
    w.fc1_bias = random_vector(a.fc1_outputs, fan(a.flat_features()), &rng);
  }
  w.fc2_weight = random_vector(cnn_fc2_weight_count(d), fan(a.concat_inputs()), &rng);
  w.fc2_bias = random_vector(a.fc2_outputs, fan(a.concat_inputs()), &rng);
  w.fc3_weight = random_vector(cnn_fc3_weight_count(d), fan(a.fc2_outputs), &rng);
  w.fc3_bias = random_vector(a.action_dim, fan(a.fc2_outputs), &rng);
  return w;
}

inline CnnArchitecture small_architecture(uint32_t side, bool pool2, uint32_t fc1) {
  CnnArchitecture a;
  a.image_height = side;
  a.image_width = side;
  a.pool_after_conv2 = pool2;
  a.fc1_outputs = fc1;
  return a;
}

// The same with spatial soft-argmax image features.
inline CnnArchitecture soft_argmax_architecture(uint32_t side, bool pool2, uint32_t fc1) {
  CnnArchitecture a = small_architecture(side, pool2, fc1);
  a.soft_argmax = true;
  return a;
}

// A prepared runtime model over two payloads the caller keeps alive.
struct RuntimeModel {
  AlignedPayload cnn, norm;
  CnnModelView view{};
  std::vector<uint8_t> arena;
  CnnWorkspace workspace{};
  CnnStatus status = CnnStatus::kOk;

  RuntimeModel(const std::vector<uint8_t>& cnn_bytes, const std::vector<uint8_t>& norm_bytes)
      : cnn(cnn_bytes), norm(norm_bytes) {
    ObservationNormalisationView n{};
    status = validate_cnn_section(cnn.data(), cnn.size(), &view);
    if (status == CnnStatus::kOk) {
      status = validate_observation_normalisation_section(this->norm.data(), this->norm.size(), &n);
    }
    if (status == CnnStatus::kOk) status = cnn_attach_normalisation(&view, n);
    if (status == CnnStatus::kOk) {
      arena.resize(cnn_arena_bytes(view));
      status = cnn_prepare(view, arena.data(), arena.size(), &workspace);
    }
  }
  CnnStatus infer(const uint8_t* image, const float* joints, float* action) const {
    const CnnImage img{image, view.dims.image_height, view.dims.image_width,
                       view.dims.image_channels};
    return cnn_infer(view, workspace, img, joints, action);
  }
};

}  // namespace gpsplace::cnn::test
