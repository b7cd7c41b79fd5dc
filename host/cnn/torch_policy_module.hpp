#pragma once
// Internal to host/cnn (policy_net.cpp, policy_trainer.cpp, quantisation_aware_tuning.cpp): the
// libtorch module behind CnnPolicyNet. The only header that includes libtorch; never include it from a public header.
#include <torch/torch.h>

#include <vector>

#include "cnn/cnn_architecture.hpp"
#include "cnn/observation_normalisation.hpp"
#include "cnn/policy_net.hpp"

namespace gpsplace::cnn {

struct TorchPolicyModuleImpl : torch::nn::Module {
  explicit TorchPolicyModuleImpl(const CnnArchitecture& architecture);

  // images: [B, H, W, C] uint8 (HWC bytes), joints: [B, J] float -> actions [B, A].
  torch::Tensor forward(const torch::Tensor& images_u8, const torch::Tensor& joints);
  // The image path alone, up to the concat with the joints: [B, concat_inputs() - J] (FC1's
  // output, else the feature points or the flattened map). What the target-position head of
  // cnn.pose_regression reads (policy_trainer.hpp).
  torch::Tensor image_features(const torch::Tensor& images_u8);
  // FC2's input (arch.fc2_inputs() columns) for image features f and raw joints.
  torch::Tensor fc2_input(const torch::Tensor& features, const torch::Tensor& joints);
  // The layers after the concat, FC2's input x [B, Ncat] to the action [B, A]: FC3(ReLU(FC2 x))
  // [+ S x]. What the head steps of cnn.head_train_steps train alone (policy_trainer.hpp).
  torch::Tensor head(const torch::Tensor& x);

  void set_normalisation(const ObservationNormalisation& n);

  // The tensors the L2 term of eq. 11 covers: every conv and linear weight, no biases.
  std::vector<torch::Tensor> regularised_weights() const;

  CnnArchitecture arch;
  torch::nn::Conv2d conv1{nullptr}, conv2{nullptr};
  torch::nn::Linear fc1{nullptr}, fc2{nullptr}, fc3{nullptr};
  // With arch.linear_skip: S, [A][Ncat] without bias, added to FC3's output; undefined otherwise.
  torch::nn::Linear skip{nullptr};
  // With arch.target_outputs = L > 0: T, [L][Nf] with bias t, the target's estimate from the
  // image features; undefined otherwise. The constants of x*(p̂) (cnn_float_weights.hpp) are
  // buffers: target_points_map [J, L], target_points_offset and relative_input [1, J].
  torch::nn::Linear target_head{nullptr};
  torch::Tensor target_points_map, target_points_offset, relative_input;
  // Soft-argmax features: log of the softmax gain beta (a parameter: beta = exp(log_gain) stays
  // > 0 as it is learnt); undefined otherwise. Coordinate grids 2x - (W-1) and 2y - (H-1).
  torch::Tensor log_softmax_gain;
  torch::Tensor grid_x, grid_y;  // [1, 1, Hf*Wf] buffers
  torch::Tensor image_mean, image_std;  // [1, C, 1, 1] buffers
  torch::Tensor joint_mean, joint_std;  // [1, J] buffers
  // [1, J] buffer of 1 and 0: FC2 reads robot input j only where it is 1 (CnnPolicyNet::
  // set_unread_robot_inputs); all 1 unless the trainer sets it.
  torch::Tensor robot_input_mask;
};
TORCH_MODULE(TorchPolicyModule);

struct CnnPolicyNet::Impl {
  explicit Impl(const CnnArchitecture& arch) : module(arch) {}
  TorchPolicyModule module;
  ObservationNormalisation normalisation;
};

// Spatial soft-argmax (cnn_section.hpp), shared by the policy module and the rounded network of
// quantisation_aware_tuning.cpp: the coordinate grids 2x - (Wf-1) and 2y - (Hf-1), [1, 1, Hf*Wf]
// each; and the feature points of maps x [B, C, Hf, Wf]: a softmax over each map of gain * x, then
// the expected coordinates X / (Wf-1), Y / (Hf-1), [B, 2C] flattened as (c, {x, y}).
void soft_argmax_grids(int64_t hf, int64_t wf, torch::Tensor* grid_x, torch::Tensor* grid_y);
torch::Tensor soft_argmax_points(const torch::Tensor& x, const torch::Tensor& gain, const torch::Tensor& grid_x,
                                 const torch::Tensor& grid_y);

// Wraps host arrays as tensors (no copy; the tensors must not outlive the arrays).
torch::Tensor image_tensor(const CnnArchitecture& arch, const uint8_t* images, size_t count);
torch::Tensor joint_tensor(const CnnArchitecture& arch, const float* joint_info, size_t count);

}  // namespace gpsplace::cnn
