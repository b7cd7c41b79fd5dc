// Integer reference forward pass (cnn_int8_reference.hpp).
#include "cnn/cnn_int8_reference.hpp"

#include <algorithm>
#include <cmath>

namespace gpsplace::cnn {
namespace {

int8_t saturate_int8(int64_t v, int32_t lo) {
  return static_cast<int8_t>(std::clamp<int64_t>(v, lo, 127));
}

// q = clamp(round_half_away(x / scale) + zero_point, -2^(bits-1), 2^(bits-1) - 1); NaN -> the
// lowest value.
int32_t quantise_value(float x, const TensorQuantisation& q, uint32_t bits = 8) {
  const int64_t lo = -(int64_t{1} << (bits - 1)), hi = (int64_t{1} << (bits - 1)) - 1;
  const float t = x / q.scale;
  if (std::isnan(t)) return static_cast<int32_t>(lo);
  const float r = std::round(std::clamp(t, -1.0e6f, 1.0e6f));  // ties away from zero
  return static_cast<int32_t>(std::clamp<int64_t>(static_cast<int64_t>(r) + q.zero_point, lo, hi));
}

std::vector<int8_t> conv3x3(const std::vector<int8_t>& in, uint32_t cin, uint32_t h, uint32_t w,
                            int32_t z_in, const Int8Layer& layer, uint32_t cout,
                            const TensorQuantisation& out_q) {
  std::vector<int8_t> out(static_cast<size_t>(cout) * h * w);
  for (uint32_t o = 0; o < cout; ++o) {
    for (uint32_t y = 0; y < h; ++y) {
      for (uint32_t x = 0; x < w; ++x) {
        int64_t acc = layer.bias[o];
        for (uint32_t i = 0; i < cin; ++i) {
          for (int ky = 0; ky < 3; ++ky) {
            for (int kx = 0; kx < 3; ++kx) {
              const int yy = static_cast<int>(y) + ky - 1, xx = static_cast<int>(x) + kx - 1;
              // Padding holds the real value 0, i.e. q = z_in: it contributes w * 0.
              if (yy < 0 || xx < 0 || yy >= static_cast<int>(h) || xx >= static_cast<int>(w)) {
                continue;
              }
              acc += static_cast<int64_t>(layer.weight[((o * cin + i) * 3 + ky) * 3 + kx]) *
                     (in[(i * h + yy) * w + xx] - z_in);
            }
          }
        }
        const int32_t r = reference_rescale(static_cast<int32_t>(acc), layer.multiplier[o],
                                            layer.shift[o]);
        out[(o * h + y) * w + x] = saturate_int8(int64_t{out_q.zero_point} + r, out_q.zero_point);
      }
    }
  }
  return out;
}

std::vector<int8_t> maxpool2x2(const std::vector<int8_t>& in, uint32_t c, uint32_t h, uint32_t w) {
  const uint32_t oh = h / 2, ow = w / 2;
  std::vector<int8_t> out(static_cast<size_t>(c) * oh * ow);
  for (uint32_t k = 0; k < c; ++k) {
    for (uint32_t y = 0; y < oh; ++y) {
      for (uint32_t x = 0; x < ow; ++x) {
        const int8_t* p = &in[(k * h + 2 * y) * w + 2 * x];
        out[(k * oh + y) * ow + x] = std::max({p[0], p[1], p[w], p[w + 1]});
      }
    }
  }
  return out;
}

// acc[o] = bias[o] + sum_i w[o][i] (x[i] - z_in), exact in 64 bits (x int8, or int16 in the
// 16-bit head).
template <typename In>
std::vector<int64_t> linear_acc(const std::vector<In>& in, int32_t z_in, const Int8Layer& layer) {
  const size_t n_out = layer.bias.size(), n_in = in.size();
  std::vector<int64_t> acc(n_out);
  for (size_t o = 0; o < n_out; ++o) {
    int64_t a = layer.bias[o];
    for (size_t i = 0; i < n_in; ++i) a += int64_t{layer.weight[o * n_in + i]} * (in[i] - z_in);
    acc[o] = a;
  }
  return acc;
}

// Requantised to `bits` (8 or 16), with the ReLU every requantised FC layer has: lo = z.
template <typename In>
std::vector<int16_t> linear_requantised(const std::vector<In>& in, int32_t z_in,
                                        const Int8Layer& layer, const TensorQuantisation& out_q,
                                        uint32_t bits) {
  const std::vector<int64_t> acc = linear_acc(in, z_in, layer);
  const int64_t hi = (int64_t{1} << (bits - 1)) - 1;
  std::vector<int16_t> out(acc.size());
  for (size_t o = 0; o < acc.size(); ++o) {
    const int32_t r = reference_rescale(static_cast<int32_t>(acc[o]), layer.multiplier[o],
                                        layer.shift[o]);
    out[o] = static_cast<int16_t>(std::clamp<int64_t>(int64_t{out_q.zero_point} + r, out_q.zero_point, hi));
  }
  return out;
}

// Soft-argmax of a CHW map (cnn_section.hpp): exact 64-bit sums, one float division per
// coordinate, quantised like the joint values (to `bits`, 8 or 16).
std::vector<int16_t> soft_argmax(const std::vector<int8_t>& in, uint32_t c, uint32_t h, uint32_t w,
                                 const std::vector<uint32_t>& table, const TensorQuantisation& out_q,
                                 uint32_t bits) {
  std::vector<int16_t> out(2 * static_cast<size_t>(c));
  const size_t pixels = static_cast<size_t>(h) * w;
  for (uint32_t k = 0; k < c; ++k) {
    const int8_t* map = &in[k * pixels];
    const int peak = *std::max_element(map, map + pixels);
    int64_t s = 0, sx = 0, sy = 0;
    for (uint32_t y = 0; y < h; ++y) {
      for (uint32_t x = 0; x < w; ++x) {
        const int64_t e = table.at(static_cast<size_t>(peak - map[y * w + x]));
        s += e;
        sx += e * (2 * int64_t{x} - (w - 1));
        sy += e * (2 * int64_t{y} - (h - 1));
      }
    }
    out[2 * k] = static_cast<int16_t>(
        quantise_value(static_cast<float>(sx) / static_cast<float>(s * (w - 1)), out_q, bits));
    out[2 * k + 1] = static_cast<int16_t>(
        quantise_value(static_cast<float>(sy) / static_cast<float>(s * (h - 1)), out_q, bits));
  }
  return out;
}

}  // namespace

int32_t reference_rescale(int32_t acc, int32_t multiplier, int32_t shift) {
  // Step 1: floor(acc * M / 2^31 + 1/2), saturating the single overflow case.
  const int64_t product = int64_t{acc} * multiplier;
  int64_t high = product + (int64_t{1} << 30);
  high = high >= 0 ? high / (int64_t{1} << 31)
                   : -((-high + (int64_t{1} << 31) - 1) / (int64_t{1} << 31));  // floor
  if (high > INT32_MAX) high = INT32_MAX;
  // Step 2: divide by 2^e, rounding half away from zero.
  const int32_t e = -shift;
  if (e == 0) return static_cast<int32_t>(high);
  const int64_t magnitude = high < 0 ? -high : high;
  const int64_t rounded = (magnitude + (int64_t{1} << (e - 1))) >> e;
  return static_cast<int32_t>(high < 0 ? -rounded : rounded);
}

CnnInt8Activations cnn_int8_reference(const CnnInt8Model& model,
                                      const ObservationNormalisation& n, const uint8_t* image,
                                      const float* joint_info) {
  const CnnArchitecture& a = model.architecture;
  const TensorQuantisation* t = model.tensors;
  const uint32_t H = a.image_height, W = a.image_width, C = a.image_channels;
  CnnInt8Activations act;
  act.input.resize(static_cast<size_t>(C) * H * W);
  for (uint32_t y = 0; y < H; ++y) {
    for (uint32_t x = 0; x < W; ++x) {
      for (uint32_t c = 0; c < C; ++c) {
        const float v = static_cast<float>(image[(y * W + x) * C + c]) / 255.0f;
        act.input[(c * H + y) * W + x] = static_cast<int8_t>(
            quantise_value((v - n.image_mean[c]) / n.image_std[c], t[kCnnQuantInput]));
      }
    }
  }
  act.conv1 = conv3x3(act.input, C, H, W, t[kCnnQuantInput].zero_point, model.conv1,
                      a.conv1_channels, t[kCnnQuantConv1Out]);
  act.pool1 = maxpool2x2(act.conv1, a.conv1_channels, H, W);
  const uint32_t H1 = H / 2, W1 = W / 2;
  act.conv2 = conv3x3(act.pool1, a.conv1_channels, H1, W1, t[kCnnQuantConv1Out].zero_point,
                      model.conv2, a.conv2_channels, t[kCnnQuantConv2Out]);
  act.features =
      a.pool_after_conv2 ? maxpool2x2(act.conv2, a.conv2_channels, H1, W1) : act.conv2;
  // The head's bits (cnn_int8_model.hpp): the concat and FC2's output, and the feature points
  // when they are the concat.
  const uint32_t head = model.head_bits;
  if (a.soft_argmax) {
    const uint32_t hf = cnn_feature_height(a.dims()), wf = cnn_feature_width(a.dims());
    act.feature_points = soft_argmax(act.features, a.conv2_channels, hf, wf, model.soft_argmax_table,
                                     t[kCnnQuantFeaturePoints], a.fc1_outputs > 0 ? 8 : head);
  }
  if (a.fc1_outputs > 0) {
    act.concat = a.soft_argmax ? linear_requantised(act.feature_points, t[kCnnQuantFeaturePoints].zero_point,
                                                    model.fc1, t[kCnnQuantConcat], head)
                               : linear_requantised(act.features, t[kCnnQuantConv2Out].zero_point, model.fc1,
                                                    t[kCnnQuantConcat], head);
  } else if (a.soft_argmax) {
    act.concat = act.feature_points;  // the feature points' tensor is the concat tensor
  } else {
    act.concat.assign(act.features.begin(), act.features.end());  // so is conv2's output (int8 head)
  }
  for (uint32_t k = 0; k < a.joint_dim; ++k) {
    const float x = (joint_info[k] - n.joint_mean[k]) / n.joint_std[k];
    act.concat.push_back(static_cast<int16_t>(quantise_value(x, t[kCnnQuantConcat], head)));
  }
  act.fc2 = linear_requantised(act.concat, t[kCnnQuantConcat].zero_point, model.fc2,
                               t[kCnnQuantFc2Out], head);
  const std::vector<int64_t> acc = linear_acc(act.fc2, t[kCnnQuantFc2Out].zero_point, model.fc3);
  act.action.resize(acc.size());
  for (size_t o = 0; o < acc.size(); ++o) {
    act.action[o] = model.fc3.output_scale[o] * static_cast<float>(static_cast<int32_t>(acc[o]));
  }
  return act;
}

}  // namespace gpsplace::cnn
