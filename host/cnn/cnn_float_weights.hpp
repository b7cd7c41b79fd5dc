#pragma once
// The CNN policy's float parameters in PyTorch's layouts: the exchange format between the
// libtorch network (policy_net.hpp), the exporter and the host reference implementations.
#include <vector>

#include "cnn/cnn_architecture.hpp"

namespace gpsplace::cnn {

struct CnnFloatWeights {
  CnnArchitecture architecture;
  std::vector<float> conv1_weight;  // [C1][C][3][3] (OIHW)
  std::vector<float> conv1_bias;    // [C1]
  std::vector<float> conv2_weight;  // [C2][C1][3][3]
  std::vector<float> conv2_bias;    // [C2]
  std::vector<float> softmax_gain;  // [1], beta > 0, with soft-argmax features; else empty
  std::vector<float> fc1_weight;    // [F1][N], N in PyTorch's flatten order (c, h, w), or the
                                    // feature points (c, {x, y}); empty if F1 = 0
  std::vector<float> fc1_bias;      // [F1]
  std::vector<float> fc2_weight;    // [F2][Ncat], inputs [features, joints]
  std::vector<float> fc2_bias;      // [F2]
  std::vector<float> fc3_weight;    // [A][F2]
  std::vector<float> fc3_bias;      // [A]
  std::vector<float> skip_weight;   // [A][Ncat] with architecture.linear_skip; else empty
};

}  // namespace gpsplace::cnn
