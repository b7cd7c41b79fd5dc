#pragma once
// The CNN policy's architecture (paper Table I) as a config: defaults are Table I; the
// section IV.A.3 variant adds a max-pool after Conv2 and uses FC1 = 15; fc1_outputs = 0 is the
// Fig. 3 variant without FC1 (flattened conv features feed FC2 directly); soft_argmax replaces
// the flattened map by feature points.
#include <cstdint>

#include "gpsplace/cnn_section.hpp"

namespace gpsplace::cnn {

struct CnnArchitecture {
  uint32_t image_height = 200;  // pixels
  uint32_t image_width = 200;
  uint32_t image_channels = 3;  // RGB
  uint32_t conv1_channels = 12;
  uint32_t conv2_channels = 10;
  bool pool_after_conv2 = false;
  uint32_t fc1_outputs = 26;  // 0: no FC1
  uint32_t joint_dim = 12;    // joint angles (6) and velocities (6)
  uint32_t fc2_outputs = 20;
  uint32_t action_dim = 6;    // joint increments, rad
  // false: Table I's flattened feature map; true: spatial soft-argmax feature points
  // (cnn_section.hpp), two per Conv2 channel, an option beyond Table I.
  bool soft_argmax = false;
  // true: a linear map S from FC2's input (image features and joints) straight to the action,
  // added to FC3's output: u = FC3(ReLU(FC2 c)) + S c (an option beyond Table I). A training-time
  // structure only: the blob never holds it, deployable_weights (linear_skip_fold.hpp) folds S
  // into FC2 and FC3 exactly, so dims() is never asked for a network with it.
  bool linear_skip = false;
  // > 0: the network estimates where the target is, p̂ = T f + t (L = target_outputs numbers, the
  // normalised target position of target_position_images.hpp, from the image features f), and
  // reads the robot inputs marked relative as (x_j − x*_j(p̂))/s_j instead of (x_j − m_j)/s_j:
  // the held object's points against where the image says they should go
  // (target_estimate_fold.hpp). A training-time structure like linear_skip: the fold makes it a
  // plain network. 0 = Table I.
  uint32_t target_outputs = 0;
  // false (only with target_outputs > 0): FC2 reads the robot inputs alone, so the image reaches
  // the action only through the target's estimate. true = Table I's concat [features, joints].
  bool image_to_fc2 = true;

  static CnnArchitecture table_i() { return CnnArchitecture{}; }
  static CnnArchitecture section_iv_a3() {
    CnnArchitecture a;
    a.pool_after_conv2 = true;
    a.fc1_outputs = 15;
    return a;
  }

  // The section's dimension words (cnn_section.hpp) and the sizes derived from them.
  CnnDims dims() const {
    return CnnDims{image_height,   image_width, image_channels, conv1_channels,
                   conv2_channels, pool_after_conv2 ? 1u : 0u, fc1_outputs, joint_dim,
                   fc2_outputs,    action_dim,
                   soft_argmax ? kCnnFeaturesSoftArgmax : kCnnFeaturesFlatten};
  }
  uint32_t flat_features() const { return cnn_flat_features(dims()); }
  uint32_t concat_inputs() const { return cnn_concat_inputs(dims()); }
  uint32_t image_feature_count() const { return concat_inputs() - joint_dim; }
  // FC2's inputs in training: [features, joints], or the joints alone without image_to_fc2.
  uint32_t fc2_inputs() const { return image_to_fc2 ? concat_inputs() : joint_dim; }
  uint32_t image_bytes() const { return image_height * image_width * image_channels; }
};

}  // namespace gpsplace::cnn
