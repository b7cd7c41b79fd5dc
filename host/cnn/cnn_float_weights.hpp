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
  std::vector<float> fc2_weight;    // [F2][Ncat], inputs [features, joints] (architecture.fc2_inputs())
  std::vector<float> fc2_bias;      // [F2]
  std::vector<float> fc3_weight;    // [A][F2]
  std::vector<float> fc3_bias;      // [A]
  std::vector<float> skip_weight;   // [A][Ncat] with architecture.linear_skip; else empty
  // With architecture.target_outputs = L > 0 (else all empty), Nf image features, J inputs:
  std::vector<float> target_weight;         // [L][Nf] T of p̂ = T f + t (learnt)
  std::vector<float> target_bias;           // [L] t
  // Constants of the task, not learnt: x*_j = sum_l map[j][l] p̂_l + offset[j] (base frame, m)
  // for the inputs j with relative_input[j] = 1 (the held object's points).
  std::vector<float> target_points_map;     // [J][L], m per normalised unit
  std::vector<float> target_points_offset;  // [J], m
  std::vector<float> relative_input;        // [J], 1 or 0
};

}  // namespace gpsplace::cnn
