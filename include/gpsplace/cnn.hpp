#pragma once
// CNN policy runtime (paper section III, Table I): validates the CNN and observation
// normalisation sections once (cnn_section.hpp), then runs inference without heap, exceptions
// or checks in the hot loop. Weights are read in place from the blob; activations live in
// ping-pong buffers carved from a caller-provided arena of cnn_arena_bytes(model) bytes.
//
// Use:
//   CnnModelView model;            validate_cnn_section(cnn_payload, cnn_len, &model)
//   ObservationNormalisationView n; validate_observation_normalisation_section(p, len, &n)
//   cnn_attach_normalisation(&model, n)
//   CnnWorkspace ws;               cnn_prepare(model, arena, cnn_arena_bytes(model), &ws)
//   per control step:              cnn_infer(model, ws, image, joint_info, action)
// The views hold pointers into the payloads: the blob must outlive them.
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/cnn_section.hpp"
#include "gpsplace/cnn_status.hpp"

namespace gpsplace {

enum class CnnNumericFormat : uint32_t {
  kFloat32 = kCnnFormatFloat32,
  kInt8 = kCnnFormatInt8,
  kInt8Head16 = kCnnFormatInt8Head16,  // int8 image path, int16 concat and FC2 output
};

// Both int8 formats: int8 weights and image path, the lookup table and conv scratch.
inline bool cnn_is_int8(CnnNumericFormat f) {
  return f == CnnNumericFormat::kInt8 || f == CnnNumericFormat::kInt8Head16;
}

// "float32", "int8" or "int8_head16" (a 16-bit head).
inline const char* cnn_numeric_format_name(CnnNumericFormat f) {
  switch (f) {
    case CnnNumericFormat::kFloat32: return "float32";
    case CnnNumericFormat::kInt8: return "int8";
    case CnnNumericFormat::kInt8Head16: return "int8_head16";
  }
  return "unknown";
}

// Layers in execution order.
enum CnnLayer : uint32_t { kCnnConv1 = 0, kCnnConv2, kCnnFc1, kCnnFc2, kCnnFc3, kCnnLayerCount };

struct CnnQuantParams {
  float scale;         // real = scale * (q - zero_point)
  int32_t zero_point;  // in [-128, 127]; 0 for the 16-bit head's tensors
};

// One layer's arrays inside the section (null where the format has no such array; FC1's are
// all null when the model has no FC1).
struct CnnLayerView {
  const float* weights_f32;     // float32: HWIO (conv) / input-major (fc)
  const float* bias_f32;
  const int8_t* weights_s8;     // int8: OHWI (conv) / output-major (fc)
  const int32_t* bias_s32;
  const int32_t* multiplier;    // requantised layers
  const int32_t* shift;
  const float* output_scale;    // int8 fc3 only: action = output_scale[c] * acc
};

struct ObservationNormalisationView {
  uint32_t joint_dim;
  uint32_t phase_input;     // 1: the last joint input is the control step's phase (cnn_section.hpp)
  uint32_t image_channels;
  const float* joint_mean;  // [joint_dim]
  const float* joint_std;   // [joint_dim], > 0
  const float* image_mean;  // [image_channels], pixel scaled to [0, 1]
  const float* image_std;   // [image_channels], > 0
};

struct CnnModelView {
  CnnNumericFormat format;
  CnnDims dims;
  CnnLayerView layers[kCnnLayerCount];
  CnnQuantParams quant[kCnnQuantTensorCount];  // int8 only (feature points: soft-argmax only)
  const float* softmax_gain_f32;               // float soft-argmax: beta, else null
  const uint32_t* soft_argmax_table;           // int8 soft-argmax: exp table [256], else null
  ObservationNormalisationView normalisation;  // set by cnn_attach_normalisation
  bool has_normalisation;
};

// The caller's image: interleaved HWC bytes (row-major, channel fastest).
struct CnnImage {
  const uint8_t* pixels;
  uint32_t height;
  uint32_t width;
  uint32_t channels;
};

// Buffers carved from the arena by cnn_prepare (owned by the caller's arena memory).
struct CnnWorkspace {
  void* ping;            // input image, pool1 output, pool2 output
  void* pong;            // conv1 output, conv2 output
  void* concat;          // FC2 input: [features (F1), joints (J)]; unused part when no FC1
                         // (int16 elements with the 16-bit head)
  void* feature_points;  // soft-argmax output (2*C2) when FC1 follows, else null
  void* fc2_out;         // (int16 elements with the 16-bit head)
  float* image_lut_f32;  // float: [C][256] normalised value of each byte value
  int8_t* image_lut_s8;  // int8:  [C][256] quantised normalised value of each byte value
  void* scratch;         // int8: the conv kernels' scratch (cnn_conv3x3_s8_scratch_bytes)
};

// Validates a kSectionCnnPolicy payload (4-byte aligned) and fills *out. Every check of the
// section happens here: dims against the maxima, length against the dims, padding and reserved
// words zero, floats finite, scales > 0, zero points, weight range, multipliers and shifts in
// range, worst-case accumulators inside int32.
CnnStatus validate_cnn_section(const uint8_t* payload, uint32_t length, CnnModelView* out);

// Validates a kSectionObservationNormalisation payload (4-byte aligned).
CnnStatus validate_observation_normalisation_section(const uint8_t* payload, uint32_t length,
                                                     ObservationNormalisationView* out);

// Binds the normalisation to the model after checking joint_dim and channel counts agree.
CnnStatus cnn_attach_normalisation(CnnModelView* model, const ObservationNormalisationView& norm);

// How many of the network's J joint inputs are entries of the state x: J, or J - 1 when the
// last is the control step's phase (the normalisation section's phase_input, cnn_section.hpp).
inline uint32_t cnn_state_input_count(const CnnModelView& model) {
  return model.dims.joint_dim - model.normalisation.phase_input;
}

// Arena bytes cnn_prepare needs for this model, including kCnnArenaAlignmentSlack so that any
// caller memory works. Computed from the dims only.
constexpr size_t kCnnArenaAlignment = 16;
constexpr size_t kCnnArenaAlignmentSlack = kCnnArenaAlignment - 1;
size_t cnn_arena_bytes(const CnnModelView& model);

// Carves the workspace from `arena` and fills the input lookup tables. The model must have
// passed validation and have its normalisation attached.
CnnStatus cnn_prepare(const CnnModelView& model, void* arena, size_t arena_bytes,
                      CnnWorkspace* out);

// One forward pass: image (checked against the model's input dims, never read out of bounds)
// and joint_info [joint_dim] (the first joint_dim entries of the state x: joint angles rad and
// velocities rad/s, then, when joint_dim > 2n, end-effector points m and their velocities m/s)
// to action [action_dim] (joint increments, rad). No other checks: the model and workspace come from validate + prepare.
CnnStatus cnn_infer(const CnnModelView& model, const CnnWorkspace& workspace,
                    const CnnImage& image, const float* joint_info, float* action);

}  // namespace gpsplace
