// The parts of the int8 kernel set (cnn_kernels.hpp) that are the same whichever
// implementation a target compiles (cnn_kernels_s8.cpp or cnn_kernels_s8_dsp.cpp).
#include "cnn_conv_s8_scratch.hpp"
#include "gpsplace/cnn_kernels.hpp"

namespace gpsplace {

size_t cnn_conv3x3_s8_scratch_bytes(uint32_t width, uint32_t in_channels, uint32_t out_channels) {
  return cnn_detail::conv_s8_scratch_layout(width, in_channels, out_channels).total_bytes;
}

// Not on the inference path (requantisation fuses the ReLU); plain C on every target.
void cnn_relu_s8(int8_t* x, uint32_t count, int32_t zero_point) {
  const int8_t z = static_cast<int8_t>(zero_point);
  for (uint32_t i = 0; i < count; ++i) x[i] = x[i] > z ? x[i] : z;
}

}  // namespace gpsplace
