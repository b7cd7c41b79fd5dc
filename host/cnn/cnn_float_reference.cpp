// Naive float forward pass in PyTorch layouts (cnn_float_reference.hpp).
#include "cnn/cnn_float_reference.hpp"

#include <algorithm>
#include <cmath>

namespace gpsplace::cnn {
namespace {

// in [cin][h][w], weight [cout][cin][3][3] -> out [cout][h][w], zero padding, ReLU.
std::vector<float> conv3x3_relu(const std::vector<float>& in, uint32_t cin, uint32_t h,
                                uint32_t w, const std::vector<float>& weight,
                                const std::vector<float>& bias, uint32_t cout) {
  std::vector<float> out(static_cast<size_t>(cout) * h * w);
  for (uint32_t o = 0; o < cout; ++o) {
    for (uint32_t y = 0; y < h; ++y) {
      for (uint32_t x = 0; x < w; ++x) {
        float acc = bias[o];
        for (uint32_t i = 0; i < cin; ++i) {
          for (int ky = 0; ky < 3; ++ky) {
            for (int kx = 0; kx < 3; ++kx) {
              const int yy = static_cast<int>(y) + ky - 1, xx = static_cast<int>(x) + kx - 1;
              if (yy < 0 || xx < 0 || yy >= static_cast<int>(h) || xx >= static_cast<int>(w)) {
                continue;
              }
              acc += weight[((o * cin + i) * 3 + ky) * 3 + kx] * in[(i * h + yy) * w + xx];
            }
          }
        }
        out[(o * h + y) * w + x] = std::max(acc, 0.0f);
      }
    }
  }
  return out;
}

std::vector<float> maxpool2x2(const std::vector<float>& in, uint32_t c, uint32_t h, uint32_t w) {
  const uint32_t oh = h / 2, ow = w / 2;
  std::vector<float> out(static_cast<size_t>(c) * oh * ow);
  for (uint32_t k = 0; k < c; ++k) {
    for (uint32_t y = 0; y < oh; ++y) {
      for (uint32_t x = 0; x < ow; ++x) {
        const float* p = &in[(k * h + 2 * y) * w + 2 * x];
        out[(k * oh + y) * ow + x] = std::max(std::max(p[0], p[1]), std::max(p[w], p[w + 1]));
      }
    }
  }
  return out;
}

// weight [out][in].
std::vector<float> linear(const std::vector<float>& in, const std::vector<float>& weight,
                          const std::vector<float>& bias, bool relu) {
  const size_t n_out = bias.size(), n_in = in.size();
  std::vector<float> out(n_out);
  for (size_t o = 0; o < n_out; ++o) {
    float acc = bias[o];
    for (size_t i = 0; i < n_in; ++i) acc += weight[o * n_in + i] * in[i];
    out[o] = relu ? std::max(acc, 0.0f) : acc;
  }
  return out;
}

// Soft-argmax feature points of a CHW map (cnn_section.hpp), in double: a reference, not a copy
// of the runtime's float sums.
std::vector<float> soft_argmax(const std::vector<float>& in, uint32_t c, uint32_t h, uint32_t w,
                               float gain) {
  std::vector<float> out(2 * static_cast<size_t>(c));
  const size_t pixels = static_cast<size_t>(h) * w;
  for (uint32_t k = 0; k < c; ++k) {
    const float* map = &in[k * pixels];
    const double peak = *std::max_element(map, map + pixels);
    double s = 0.0, sx = 0.0, sy = 0.0;
    for (uint32_t y = 0; y < h; ++y) {
      for (uint32_t x = 0; x < w; ++x) {
        const double e = std::exp(static_cast<double>(gain) * (map[y * w + x] - peak));
        s += e;
        sx += e * (2.0 * x - (w - 1.0));
        sy += e * (2.0 * y - (h - 1.0));
      }
    }
    out[2 * k] = static_cast<float>(sx / (s * (w - 1.0)));
    out[2 * k + 1] = static_cast<float>(sy / (s * (h - 1.0)));
  }
  return out;
}

}  // namespace

CnnFloatActivations cnn_float_reference(const CnnFloatWeights& weights,
                                        const ObservationNormalisation& n,
                                        const uint8_t* image, const float* joint_info) {
  const CnnArchitecture& a = weights.architecture;
  const uint32_t H = a.image_height, W = a.image_width, C = a.image_channels;
  CnnFloatActivations act;
  act.input.resize(static_cast<size_t>(C) * H * W);
  for (uint32_t y = 0; y < H; ++y) {
    for (uint32_t x = 0; x < W; ++x) {
      for (uint32_t c = 0; c < C; ++c) {
        const float v = static_cast<float>(image[(y * W + x) * C + c]) / 255.0f;
        act.input[(c * H + y) * W + x] = (v - n.image_mean[c]) / n.image_std[c];
      }
    }
  }
  act.conv1 = conv3x3_relu(act.input, C, H, W, weights.conv1_weight, weights.conv1_bias,
                           a.conv1_channels);
  act.pool1 = maxpool2x2(act.conv1, a.conv1_channels, H, W);
  const uint32_t H1 = H / 2, W1 = W / 2;
  act.conv2 = conv3x3_relu(act.pool1, a.conv1_channels, H1, W1, weights.conv2_weight,
                           weights.conv2_bias, a.conv2_channels);
  act.features =
      a.pool_after_conv2 ? maxpool2x2(act.conv2, a.conv2_channels, H1, W1) : act.conv2;
  const std::vector<float>* image_features = &act.features;
  if (a.soft_argmax) {
    const uint32_t hf = cnn_feature_height(a.dims()), wf = cnn_feature_width(a.dims());
    act.feature_points = soft_argmax(act.features, a.conv2_channels, hf, wf, weights.softmax_gain.at(0));
    image_features = &act.feature_points;
  }
  std::vector<float> concat;
  if (a.fc1_outputs > 0) {
    act.fc1 = linear(*image_features, weights.fc1_weight, weights.fc1_bias, true);
    concat = act.fc1;
  } else {
    concat = *image_features;
  }
  act.joints.resize(a.joint_dim);
  for (uint32_t k = 0; k < a.joint_dim; ++k) {
    act.joints[k] = (joint_info[k] - n.joint_mean[k]) / n.joint_std[k];
  }
  concat.insert(concat.end(), act.joints.begin(), act.joints.end());
  act.fc2 = linear(concat, weights.fc2_weight, weights.fc2_bias, true);
  act.action = linear(act.fc2, weights.fc3_weight, weights.fc3_bias, false);
  if (a.linear_skip) {  // u += S c (cnn_architecture.hpp)
    const std::vector<float> skip = linear(concat, weights.skip_weight, std::vector<float>(a.action_dim, 0.0f), false);
    for (uint32_t k = 0; k < a.action_dim; ++k) act.action[k] += skip[k];
  }
  return act;
}

}  // namespace gpsplace::cnn
