#pragma once
// Internal: the Cortex-M4 DSP-extension (ARMv7E-M) instructions the int8 DSP kernels use
// (cnn_kernels_s8_dsp.cpp), one inline function each, and the two hot blocks of the conv
// (4 taps of a 2 x 2 block, the requantisation of a 2 x 2 block) as one asm block each. Where the
// compiler targets the DSP extension they are ACLE intrinsics (<arm_acle.h>) or inline assembly
// (GCC's ACLE has no rotated forms, does not fold a C rotate into SXTB16, and schedules the
// blocks with spills); elsewhere an exact C model of the same instructions (lane-wise, wrapping),
// so that the same kernel source also runs on the host under the shared kernel tests and the
// sanitizers. This is the only target-dependent file of the kernels. Lanes: "lo" is bits 0-15.
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/cnn_fixed_point.hpp"

#if defined(__ARM_FEATURE_DSP) && defined(__ARM_FEATURE_SIMD32)
#include <arm_acle.h>
#define GPSPLACE_CNN_DSP_NATIVE 1
#else
#define GPSPLACE_CNN_DSP_NATIVE 0
#endif

namespace gpsplace {
namespace cnn_dsp {

#if GPSPLACE_CNN_DSP_NATIVE

// (sext(byte 0), sext(byte 2)).
inline uint32_t sxtb16(uint32_t x) {
  return static_cast<uint32_t>(__sxtb16(static_cast<int32_t>(x)));
}

// (sext(byte 1), sext(byte 3)).
inline uint32_t sxtb16_ror8(uint32_t x) {
  uint32_t r;
  __asm__("sxtb16 %0, %1, ror #8" : "=r"(r) : "r"(x));
  return r;
}

// (a.lo + sext(byte 0), a.hi + sext(byte 2)), each lane mod 2^16.
inline uint32_t sxtab16(uint32_t a, uint32_t x) {
  return static_cast<uint32_t>(__sxtab16(static_cast<int32_t>(a), static_cast<int32_t>(x)));
}

// (a.lo + sext(byte 1), a.hi + sext(byte 3)), each lane mod 2^16.
inline uint32_t sxtab16_ror8(uint32_t a, uint32_t x) {
  uint32_t r;
  __asm__("sxtab16 %0, %1, %2, ror #8" : "=r"(r) : "r"(a), "r"(x));
  return r;
}

// acc + a.lo * b.lo + a.hi * b.hi (signed 16 x 16 products), mod 2^32.
inline int32_t smlad(uint32_t a, uint32_t b, int32_t acc) {
  return __smlad(static_cast<int32_t>(a), static_cast<int32_t>(b), acc);
}

// (lo.lo, hi.lo) (PKHBT) and (lo.hi, hi.hi) (PKHTB): GCC emits two instructions for each as C.
inline uint32_t pack_lo_lo(uint32_t lo, uint32_t hi) {
  uint32_t r;
  __asm__("pkhbt %0, %1, %2, lsl #16" : "=r"(r) : "r"(lo), "r"(hi));
  return r;
}
inline uint32_t pack_hi_hi(uint32_t lo, uint32_t hi) {
  uint32_t r;
  __asm__("pkhtb %0, %2, %1, asr #16" : "=r"(r) : "r"(lo), "r"(hi));
  return r;
}

// v saturated to [-128, 127] (SSAT #8).
inline int32_t ssat8(int32_t v) { return __ssat(v, 8); }

// Byte-wise signed max: SSUB8 sets the GE flag of each byte where a >= b, SEL picks by it.
inline uint32_t max_s8x4(uint32_t a, uint32_t b) {
  uint32_t r;
  __asm__("ssub8 %0, %1, %2\n\tsel %0, %1, %2" : "=&r"(r) : "r"(a), "r"(b) : "cc");
  return r;
}

// One step of the conv's 2 x 2 block (cnn_kernels_s8_dsp.cpp) over 4 taps, as one asm block so
// that it is exactly 4 LDRD + 8 SMLAD (GCC splits and reschedules the loads otherwise, and
// runs out of registers): w points at 4 q15 weights of channel o (channel o + 1's are kStrideW
// bytes further), x at 4 q15 of pixel 0 (pixel 1's are kStrideX bytes further); both advance by
// 8 bytes. a[c][p] += sum_j w_c[j] * x_p[j]. Strides: multiples of 4, at most 1020 (LDRD's
// immediate offset).
template <uint32_t kStrideW, uint32_t kStrideX>
inline void mac_2x2_taps4(const int16_t*& w, const int16_t*& x, int32_t& a00, int32_t& a01,
                          int32_t& a10, int32_t& a11) {
  static_assert(kStrideW % 4 == 0 && kStrideW <= 1020 && kStrideX % 4 == 0 && kStrideX <= 1020,
                "LDRD immediate offset");
  uint32_t y0, y1, v0, v1, x0, x1;
  __asm__(
      "ldrd %[y0], %[y1], [%[x], %[sx]]\n\t"  // pixel 1
      "ldrd %[v0], %[v1], [%[w], %[sw]]\n\t"  // channel 1
      "smlad %[a11], %[v0], %[y0], %[a11]\n\t"
      "smlad %[a11], %[v1], %[y1], %[a11]\n\t"
      "ldrd %[x0], %[x1], [%[x]], #8\n\t"  // pixel 0
      "smlad %[a10], %[v0], %[x0], %[a10]\n\t"
      "smlad %[a10], %[v1], %[x1], %[a10]\n\t"
      "ldrd %[v0], %[v1], [%[w]], #8\n\t"  // channel 0
      "smlad %[a00], %[v0], %[x0], %[a00]\n\t"
      "smlad %[a00], %[v1], %[x1], %[a00]\n\t"
      "smlad %[a01], %[v0], %[y0], %[a01]\n\t"
      "smlad %[a01], %[v1], %[y1], %[a01]"
      : [a00] "+r"(a00), [a01] "+r"(a01), [a10] "+r"(a10), [a11] "+r"(a11), [w] "+r"(w),
        [x] "+r"(x), [y0] "=&r"(y0), [y1] "=&r"(y1), [v0] "=&r"(v0), [v1] "=&r"(v1),
        [x0] "=&r"(x0), [x1] "=&r"(x1)
      : [sw] "n"(kStrideW), [sx] "n"(kStrideX)
      : "memory");
}

// The fused ReLU requantisation (cnn_fixed_point.hpp) of a 2 x 2 block and its four byte stores,
// as one asm block (GCC copies the SMLAL accumulator pair and spills otherwise): f points at
// channel o's CnnFusedRescale, channel o + 1's is kEntry bytes further; for c, p in {0, 1}
//   d_p[c] = ssat8(z + (hi32(max(a_cp, 0) * M_c + R_c) >> s_c)),   d_0 = d0, d_1 = d1.
// Per output BIC, LDRD (R), SMLAL, ASR, ADD, SSAT, STRB; per channel two LDR (M, s).
template <uint32_t kEntry>
inline void requantise_relu_store_2x2(int32_t a00, int32_t a01, int32_t a10, int32_t a11,
                                      const CnnFusedRescale* f, int32_t z, int8_t* d0,
                                      int8_t* d1) {
  static_assert(offsetof(CnnFusedRescale, multiplier) == 0 &&
                    offsetof(CnnFusedRescale, round_lo) == 4 &&
                    offsetof(CnnFusedRescale, round_hi) == 8 &&
                    offsetof(CnnFusedRescale, hi_shift) == 12,
                "layout used by the asm below");
  static_assert(kEntry % 4 == 0 && kEntry + 12 <= 1020, "LDR / LDRD immediate offsets");
  uint32_t m, s, lo, hi;
  __asm__ volatile(
      "ldr %[m], [%[f]]\n\t"
      "ldr %[s], [%[f], #12]\n\t"
      "bic %[a00], %[a00], %[a00], asr #31\n\t"
      "ldrd %[lo], %[hi], [%[f], #4]\n\t"
      "smlal %[lo], %[hi], %[a00], %[m]\n\t"
      "asr %[hi], %[hi], %[s]\n\t"
      "add %[hi], %[hi], %[z]\n\t"
      "ssat %[hi], #8, %[hi]\n\t"
      "strb %[hi], [%[d0]]\n\t"
      "bic %[a01], %[a01], %[a01], asr #31\n\t"
      "ldrd %[lo], %[hi], [%[f], #4]\n\t"
      "smlal %[lo], %[hi], %[a01], %[m]\n\t"
      "asr %[hi], %[hi], %[s]\n\t"
      "add %[hi], %[hi], %[z]\n\t"
      "ssat %[hi], #8, %[hi]\n\t"
      "strb %[hi], [%[d1]]\n\t"
      "ldr %[m], [%[f], %[e0]]\n\t"
      "ldr %[s], [%[f], %[e12]]\n\t"
      "bic %[a10], %[a10], %[a10], asr #31\n\t"
      "ldrd %[lo], %[hi], [%[f], %[e4]]\n\t"
      "smlal %[lo], %[hi], %[a10], %[m]\n\t"
      "asr %[hi], %[hi], %[s]\n\t"
      "add %[hi], %[hi], %[z]\n\t"
      "ssat %[hi], #8, %[hi]\n\t"
      "strb %[hi], [%[d0], #1]\n\t"
      "bic %[a11], %[a11], %[a11], asr #31\n\t"
      "ldrd %[lo], %[hi], [%[f], %[e4]]\n\t"
      "smlal %[lo], %[hi], %[a11], %[m]\n\t"
      "asr %[hi], %[hi], %[s]\n\t"
      "add %[hi], %[hi], %[z]\n\t"
      "ssat %[hi], #8, %[hi]\n\t"
      "strb %[hi], [%[d1], #1]"
      : [a00] "+r"(a00), [a01] "+r"(a01), [a10] "+r"(a10), [a11] "+r"(a11), [m] "=&r"(m),
        [s] "=&r"(s), [lo] "=&r"(lo), [hi] "=&r"(hi)
      : [f] "r"(f), [z] "r"(z), [d0] "r"(d0), [d1] "r"(d1), [e0] "n"(kEntry),
        [e4] "n"(kEntry + 4), [e12] "n"(kEntry + 12)
      : "memory");
}

#else  // exact C model of the same instructions

inline uint32_t lane(int32_t v) { return static_cast<uint32_t>(v) & 0xffffu; }
inline int32_t sbyte(uint32_t x, unsigned b) {
  return static_cast<int8_t>((x >> (8u * b)) & 0xffu);
}
inline int32_t shalf(uint32_t x, unsigned h) {
  return static_cast<int16_t>((x >> (16u * h)) & 0xffffu);
}

inline uint32_t sxtb16(uint32_t x) { return lane(sbyte(x, 0)) | lane(sbyte(x, 2)) << 16; }
inline uint32_t sxtb16_ror8(uint32_t x) { return lane(sbyte(x, 1)) | lane(sbyte(x, 3)) << 16; }
inline uint32_t sxtab16(uint32_t a, uint32_t x) {
  return lane(shalf(a, 0) + sbyte(x, 0)) | lane(shalf(a, 1) + sbyte(x, 2)) << 16;
}
inline uint32_t sxtab16_ror8(uint32_t a, uint32_t x) {
  return lane(shalf(a, 0) + sbyte(x, 1)) | lane(shalf(a, 1) + sbyte(x, 3)) << 16;
}
inline int32_t smlad(uint32_t a, uint32_t b, int32_t acc) {
  const uint32_t p0 = static_cast<uint32_t>(shalf(a, 0) * shalf(b, 0));
  const uint32_t p1 = static_cast<uint32_t>(shalf(a, 1) * shalf(b, 1));
  return static_cast<int32_t>(static_cast<uint32_t>(acc) + p0 + p1);
}
inline uint32_t pack_lo_lo(uint32_t lo, uint32_t hi) { return (lo & 0xffffu) | (hi << 16); }
inline uint32_t pack_hi_hi(uint32_t lo, uint32_t hi) { return (lo >> 16) | (hi & 0xffff0000u); }
inline int32_t ssat8(int32_t v) { return v < -128 ? -128 : (v > 127 ? 127 : v); }
inline uint32_t max_s8x4(uint32_t a, uint32_t b) {
  uint32_t r = 0;
  for (unsigned k = 0; k < 4; ++k) {
    const int32_t m = sbyte(a, k) >= sbyte(b, k) ? sbyte(a, k) : sbyte(b, k);
    r |= (static_cast<uint32_t>(m) & 0xffu) << (8u * k);
  }
  return r;
}

template <uint32_t kStrideW, uint32_t kStrideX>  // limits: checked by the native version
inline void mac_2x2_taps4(const int16_t*& w, const int16_t*& x, int32_t& a00, int32_t& a01,
                          int32_t& a10, int32_t& a11) {
  const int16_t* v = w + kStrideW / 2;
  const int16_t* y = x + kStrideX / 2;
  for (unsigned j = 0; j < 4; ++j) {
    a00 = static_cast<int32_t>(static_cast<uint32_t>(a00) + static_cast<uint32_t>(w[j] * x[j]));
    a01 = static_cast<int32_t>(static_cast<uint32_t>(a01) + static_cast<uint32_t>(w[j] * y[j]));
    a10 = static_cast<int32_t>(static_cast<uint32_t>(a10) + static_cast<uint32_t>(v[j] * x[j]));
    a11 = static_cast<int32_t>(static_cast<uint32_t>(a11) + static_cast<uint32_t>(v[j] * y[j]));
  }
  w += 4;
  x += 4;
}

template <uint32_t kEntry>
inline void requantise_relu_store_2x2(int32_t a00, int32_t a01, int32_t a10, int32_t a11,
                                      const CnnFusedRescale* f, int32_t z, int8_t* d0,
                                      int8_t* d1) {
  const CnnFusedRescale* f1 = reinterpret_cast<const CnnFusedRescale*>(
      reinterpret_cast<const uint8_t*>(f) + kEntry);
  d0[0] = static_cast<int8_t>(ssat8(z + cnn_rescale_fused_nonnegative(a00 > 0 ? a00 : 0, *f)));
  d1[0] = static_cast<int8_t>(ssat8(z + cnn_rescale_fused_nonnegative(a01 > 0 ? a01 : 0, *f)));
  d0[1] = static_cast<int8_t>(ssat8(z + cnn_rescale_fused_nonnegative(a10 > 0 ? a10 : 0, *f1)));
  d1[1] = static_cast<int8_t>(ssat8(z + cnn_rescale_fused_nonnegative(a11 > 0 ? a11 : 0, *f1)));
}

#endif

// Both lanes = v (v in int16 range).
inline uint32_t dup16(int32_t v) { return (static_cast<uint32_t>(v) & 0xffffu) * 0x00010001u; }

}  // namespace cnn_dsp
}  // namespace gpsplace
