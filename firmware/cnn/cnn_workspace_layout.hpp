#pragma once
// Internal: where cnn_prepare puts each workspace buffer inside the arena, computed from the
// model's dims alone (cnn_arena_bytes and cnn_prepare share it, so the size is known before
// anything is assigned). Element size is 4 bytes (float32 model) or 1 byte (int8 model); with the
// 16-bit head (kCnnFormatInt8Head16) the concat and fc2 buffers hold 2-byte elements.
//   ping:   max(H*W*C, H1*W1*C1, Hf*Wf*C2 when pooled twice)  input, pool1, pool2 outputs
//   pong:   max(H*W*C1, H1*W1*C2)                              conv1, conv2 outputs
//   concat: (F1 or N) + J                                      FC2 input
//   points: 2*C2 with soft-argmax and FC1, else 0              feature points (FC1 input)
//   fc2:    F2
//   lut:    C*256                                              input lookup table
//   scratch (int8 only): max(conv scratch of Conv1 on H x W x C -> C1, of Conv2 on
//           H1 x W1 x C1 -> C2), bytes (cnn_conv3x3_s8_scratch_bytes: im2col columns, q15
//           weights and requantisation constants of the DSP kernels; reserved on every target)
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/cnn.hpp"
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace {
namespace cnn_detail {

struct WorkspaceLayout {
  size_t ping_offset, pong_offset, concat_offset, points_offset, fc2_offset, lut_offset,
      scratch_offset;
  size_t total_bytes;  // from a 16-byte aligned base
};

inline size_t align_up(size_t bytes) {
  return (bytes + kCnnArenaAlignment - 1) / kCnnArenaAlignment * kCnnArenaAlignment;
}

inline size_t max_of(size_t a, size_t b) { return a > b ? a : b; }

inline WorkspaceLayout workspace_layout(const CnnModelView& model) {
  const CnnDims& d = model.dims;
  const size_t element = model.format == CnnNumericFormat::kFloat32 ? 4 : 1;
  const size_t head_element = model.format == CnnNumericFormat::kInt8Head16 ? 2 : element;
  const size_t image = static_cast<size_t>(d.image_height) * d.image_width;
  const size_t pooled = static_cast<size_t>(cnn_pool1_height(d)) * cnn_pool1_width(d);
  size_t ping = max_of(image * d.image_channels, pooled * d.conv1_channels);
  if (d.pool_after_conv2) ping = max_of(ping, cnn_flat_features(d));
  const size_t pong = max_of(image * d.conv1_channels, pooled * d.conv2_channels);
  WorkspaceLayout l;
  l.ping_offset = 0;
  l.pong_offset = l.ping_offset + align_up(ping * element);
  l.concat_offset = l.pong_offset + align_up(pong * element);
  l.points_offset = l.concat_offset + align_up(cnn_concat_inputs(d) * head_element);
  const size_t points = cnn_soft_argmax(d) && d.fc1_outputs ? cnn_flat_features(d) : 0;
  l.fc2_offset = l.points_offset + align_up(points * element);
  l.lut_offset = l.fc2_offset + align_up(d.fc2_outputs * head_element);
  l.scratch_offset = l.lut_offset + align_up(256u * d.image_channels * element);
  size_t scratch = 0;
  if (cnn_is_int8(model.format)) {
    scratch = max_of(
        cnn_conv3x3_s8_scratch_bytes(d.image_width, d.image_channels, d.conv1_channels),
        cnn_conv3x3_s8_scratch_bytes(cnn_pool1_width(d), d.conv1_channels, d.conv2_channels));
  }
  l.total_bytes = l.scratch_offset + align_up(scratch);
  return l;
}

}  // namespace cnn_detail
}  // namespace gpsplace
