#pragma once
// Internal: the scratch buffer of one int8 3x3 convolution (cnn_conv3x3_s8_scratch_bytes), laid
// out from (width, in_channels, out_channels) alone, so that the workspace layout sizes it from
// the blob's dims before any memory is assigned. The DSP kernels (cnn_kernels_s8_dsp.cpp) fill
// it on every call; the portable kernels use none of it, but every target reserves the same
// bytes so that one arena size (cnn_arena_bytes, `gpsplace` tools on the host) fits the device.
//
// Sizes, with K = 9 * in_channels taps x channels per output, Kp = K rounded up to a multiple
// of 4 (two 32-bit loads of two q15 each), Cp = out_channels rounded up to even (2-channel
// blocks) and a window row of (width + 2) pixels (one zero pixel of "same" padding each side):
//   weights  int16 [Cp][Kp]         the OHWI weights sign-extended, zero padded to Kp and Cp
//   requant  ConvChannelRequant [Cp] bias and fused requantisation constants per channel
//   window   int16 [3][row]         three input rows as x - z_in, row = (width + 2) * in_channels
//                                   rounded up to even halfwords (each row 4-byte aligned)
//   columns  int16 [2][Kp]          the im2col columns of two output pixels
// Every region starts at a multiple of 8 bytes from the (8-byte aligned) scratch base.
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/cnn_fixed_point.hpp"

namespace gpsplace {
namespace cnn_detail {

struct ConvChannelRequant {
  int32_t bias;            // accumulator start, in units of s_in * s_w[c]
  CnnFusedRescale rescale;  // cnn_fixed_point.hpp; valid when the channel is fusable
};

struct ConvS8ScratchLayout {
  uint32_t taps;         // K
  uint32_t taps_padded;  // Kp
  uint32_t channels_padded;  // Cp
  uint32_t window_row;   // int16 elements per window row
  size_t weights_offset, requant_offset, window_offset, columns_offset;
  size_t total_bytes;
};

inline size_t conv_s8_align8(size_t bytes) { return (bytes + 7u) / 8u * 8u; }

inline ConvS8ScratchLayout conv_s8_scratch_layout(uint32_t width, uint32_t in_channels,
                                                  uint32_t out_channels) {
  ConvS8ScratchLayout l;
  l.taps = 9u * in_channels;
  l.taps_padded = (l.taps + 3u) / 4u * 4u;
  l.channels_padded = (out_channels + 1u) / 2u * 2u;
  l.window_row = ((width + 2u) * in_channels + 1u) / 2u * 2u;
  l.weights_offset = 0;
  l.requant_offset = l.weights_offset +
                     conv_s8_align8(static_cast<size_t>(l.channels_padded) * l.taps_padded * 2u);
  l.window_offset =
      l.requant_offset + conv_s8_align8(l.channels_padded * sizeof(ConvChannelRequant));
  l.columns_offset = l.window_offset + conv_s8_align8(3u * static_cast<size_t>(l.window_row) * 2u);
  l.total_bytes = l.columns_offset + conv_s8_align8(2u * static_cast<size_t>(l.taps_padded) * 2u);
  return l;
}

}  // namespace cnn_detail
}  // namespace gpsplace
