// Arena sizing and workspace preparation of the CNN policy (cnn.hpp).
#include "cnn_workspace_layout.hpp"
#include "gpsplace/cnn_fixed_point.hpp"

namespace gpsplace {

size_t cnn_arena_bytes(const CnnModelView& model) {
  return cnn_detail::workspace_layout(model).total_bytes + kCnnArenaAlignmentSlack;
}

CnnStatus cnn_prepare(const CnnModelView& model, void* arena, size_t arena_bytes,
                      CnnWorkspace* out) {
  if (arena == nullptr || out == nullptr) return CnnStatus::kNullArgument;
  if (!model.has_normalisation) return CnnStatus::kMissingNormalisation;
  const uintptr_t start = reinterpret_cast<uintptr_t>(arena);
  const size_t skip = static_cast<size_t>((kCnnArenaAlignment - (start % kCnnArenaAlignment)) %
                                          kCnnArenaAlignment);
  const cnn_detail::WorkspaceLayout l = cnn_detail::workspace_layout(model);
  if (arena_bytes < skip || arena_bytes - skip < l.total_bytes) return CnnStatus::kArenaTooSmall;
  uint8_t* base = static_cast<uint8_t*>(arena) + skip;

  CnnWorkspace ws;
  ws.ping = base + l.ping_offset;
  ws.pong = base + l.pong_offset;
  ws.concat = base + l.concat_offset;
  ws.fc2_out = base + l.fc2_offset;
  ws.feature_points =
      cnn_soft_argmax(model.dims) && model.dims.fc1_outputs ? base + l.points_offset : nullptr;
  ws.image_lut_f32 = nullptr;
  ws.image_lut_s8 = nullptr;
  ws.scratch = cnn_is_int8(model.format) ? base + l.scratch_offset : nullptr;

  // Input lookup table: the normalised network input of every byte value of every channel,
  // x = (v / 255 - mean[c]) / std[c] (the same float operations as the trainer's forward pass).
  // Int8: q = clamp(round_half_away(x / s_in) + z_in, -128, 127).
  const ObservationNormalisationView& n = model.normalisation;
  const uint32_t channels = model.dims.image_channels;
  if (model.format == CnnNumericFormat::kFloat32) {
    ws.image_lut_f32 = reinterpret_cast<float*>(base + l.lut_offset);
  } else {
    ws.image_lut_s8 = reinterpret_cast<int8_t*>(base + l.lut_offset);
  }
  const CnnQuantParams in = model.quant[kCnnQuantInput];
  for (uint32_t c = 0; c < channels; ++c) {
    for (uint32_t v = 0; v < 256; ++v) {
      const float x = (static_cast<float>(v) / 255.0f - n.image_mean[c]) / n.image_std[c];
      if (ws.image_lut_f32 != nullptr) {
        ws.image_lut_f32[c * 256 + v] = x;
      } else {
        const int32_t q = cnn_round_clamp(x / in.scale, -1024, 1024) + in.zero_point;
        ws.image_lut_s8[c * 256 + v] = static_cast<int8_t>(q < -128 ? -128 : (q > 127 ? 127 : q));
      }
    }
  }
  *out = ws;
  return CnnStatus::kOk;
}

}  // namespace gpsplace
