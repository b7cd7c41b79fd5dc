// TVLG executor (tvlg.hpp).
//
// Bit identity: every multiply-accumulate is acc = acc + a*b with the product rounded first.
// On the Cortex-M4F that is exactly what VMLA.F32 computes (a chained, not fused, multiply-
// accumulate), so the target uses it: GCC does not emit VMLA for cortex-m4 by itself, and
// without it K x costs ~21 instructions per column of K instead of ~7. The host uses the
// plain C expression, compiled with -ffp-contract=off.
#include "gpsplace/tvlg.hpp"

#include <stddef.h>
#include <string.h>

#include "gpsplace/safety_clamp.hpp"

namespace gpsplace {
namespace {

#if defined(__arm__) && defined(__ARM_FP) && (__ARM_FP & 4)
#define GPSPLACE_ARM_VFP 1
#endif

inline float mac(float acc, float a, float b) {
#ifdef GPSPLACE_ARM_VFP
  __asm__("vmla.f32 %0, %1, %2" : "+t"(acc) : "t"(a), "t"(b));
  return acc;
#else
  return acc + a * b;
#endif
}

// u = k + K x for any dU (K column-major dU x dX).
void affine_generic(const float* gain, const float* offset, const float* x, uint32_t dx,
                    uint32_t du, float* u) {
  for (uint32_t i = 0; i < du; ++i) u[i] = offset[i];
  for (uint32_t j = 0; j < dx; ++j) {
    const float xj = x[j];
    const float* column = gain + j * du;
    for (uint32_t i = 0; i < du; ++i) u[i] = mac(u[i], column[i], xj);
  }
}

#ifdef GPSPLACE_ARM_VFP
// ---- dU = 6 (the UR10) on the Cortex-M4F: hand-scheduled VFP and integer blocks. Instruction
// counts below are per executed instruction (the target's cost model, bench_main.cpp).

// Six standard normal draws into eps[0..6): exactly rng_gaussian called six times. The fast path
// of all six draws is one block with the xoshiro128** state in core registers and the draws in
// s8-s13 (one VSTM at the end), 18 instructions per draw:
//   8 for the generator step (the rotl(s3, 11) of each step is folded into the next step's
//     s3 ^= s1 as a shifted operand; s1 alternates between two registers instead of a move),
//   5 for the layer, the table entry and the bias test (ZigguratTables::bias),
//   5 for x = j * w[layer] (VMOV of j and the w bits into s14/s15, VCVT, VMUL).
// The first draw that fails the test leaves the block with the state advanced past its bits;
// that draw takes rng_gaussian_slow and the block resumes at the next draw.
#define GPSPLACE_DRAW(EXIT, S1, S1_NEXT, EPS)                                      \
  "add %[r], " S1 ", " S1 ", lsl #2\n\t"     /* bits = rotl(s1 * 5, 7) * 9 */     \
  "ror %[r], %[r], #25\n\t"                                                      \
  "add %[r], %[r], %[r], lsl #3\n\t"                                             \
  "eor %[s2], %[s2], %[s0]\n\t"              /* s2 ^= s0 */                       \
  "eor %[s3], " S1 ", %[s3], ror #21\n\t"    /* s3 = rotl(s3, 11) ^ s1 */         \
  "eor " S1_NEXT ", " S1 ", %[s2]\n\t"       /* s1 ^= s2 */                       \
  "eor %[s2], %[s2], " S1 ", lsl #9\n\t"     /* s2 ^= s1 << 9 (s1 before) */      \
  "eor %[s0], %[s0], %[s3]\n\t"              /* s0 ^= s3 (rotation pending) */    \
  "and %[layer], %[r], #127\n\t"                                                 \
  "ldr %[c], [%[bias], %[layer], lsl #2]\n\t"                                    \
  "add %[slow], %[c], %[r], asr #7\n\t"      /* j + bias */                       \
  "cmp %[slow], %[c], lsl #1\n\t"                                                \
  "bhi " EXIT "\n\t"                                                             \
  "sub %[slow], %[slow], %[c]\n\t"           /* j */                              \
  "ldr %[c], [%[w], %[layer], lsl #2]\n\t"                                       \
  "vmov s14, s15, %[slow], %[c]\n\t"                                             \
  "vcvt.f32.s32 s14, s14\n\t"                                                    \
  "vmul.f32 " EPS ", s14, s15\n\t"

// The six draws from draw 0 (first line) or from draw `start` (resuming after a slow draw: the
// earlier draws back into s8-s13, then to draw `start` with s1 in the register it reads).
#define GPSPLACE_FILL6_ENTRY                                         \
  "ldrd %[s0], %[s1], [%[rng]]\n\t"                                  \
  "ldrd %[s2], %[s3], [%[rng], #8]\n\t"                              \
  "ror %[s3], %[s3], #11\n\t" /* rotl(s3, 11) waits for each step */
#define GPSPLACE_FILL6_RESUME      \
  "vldmia %[eps], {s8-s13}\n\t"    \
  "mov %[s1n], %[s1]\n\t"          \
  "cmp %[start], #2\n\t"           \
  "blo 1f\n\t"                     \
  "beq 2f\n\t"                     \
  "cmp %[start], #4\n\t"           \
  "blo 3f\n\t"                     \
  "beq 4f\n\t"                     \
  "b 5f\n"
#define GPSPLACE_FILL6_DRAWS                                                         \
  "0:\n\t" GPSPLACE_DRAW("10f", "%[s1]", "%[s1n]", "s8")                             \
  "1:\n\t" GPSPLACE_DRAW("11f", "%[s1n]", "%[s1]", "s9")                             \
  "2:\n\t" GPSPLACE_DRAW("12f", "%[s1]", "%[s1n]", "s10")                            \
  "3:\n\t" GPSPLACE_DRAW("13f", "%[s1n]", "%[s1]", "s11")                            \
  "4:\n\t" GPSPLACE_DRAW("14f", "%[s1]", "%[s1n]", "s12")                            \
  "5:\n\t" GPSPLACE_DRAW("15f", "%[s1n]", "%[s1]", "s13")                            \
  "mov %[slow], #0\n\t" /* the remaining draws all on the fast path */              \
  "b 19f\n"                                                                          \
  "10:\n\t" "mov %[s1], %[s1n]\n\t" "mov %[slow], #1\n\t" "b 19f\n"                 \
  "11:\n\t" "mov %[slow], #2\n\t" "b 19f\n"                                          \
  "12:\n\t" "mov %[s1], %[s1n]\n\t" "mov %[slow], #3\n\t" "b 19f\n"                 \
  "13:\n\t" "mov %[slow], #4\n\t" "b 19f\n"                                          \
  "14:\n\t" "mov %[s1], %[s1n]\n\t" "mov %[slow], #5\n\t" "b 19f\n"                 \
  "15:\n\t" "mov %[slow], #6\n"                                                      \
  "19:\n\t"                                                                          \
  "ror %[s3], %[s3], #21\n\t"                                                        \
  "strd %[s0], %[s1], [%[rng]]\n\t"                                                  \
  "strd %[s2], %[s3], [%[rng], #8]\n\t"                                              \
  "vstmia %[eps], {s8-s13}\n\t"
#define GPSPLACE_FILL6_OUTPUTS                                                             \
  : [s0] "=&r"(s0), [s1] "=&r"(s1), [s1n] "=&r"(s1_next), [s2] "=&r"(s2), [s3] "=&r"(s3), \
    [r] "=&r"(*bits), [layer] "=&r"(*layer), [c] "=&r"(c), [slow] "=&r"(slow)
#define GPSPLACE_FILL6_INPUTS                                                   \
  : [rng] "r"(rng->s), [bias] "r"(detail::kZiggurat.bias), [w] "r"(detail::kZiggurat.w), \
    [eps] "r"(eps)
#define GPSPLACE_FILL6_CLOBBERS \
  : "s8", "s9", "s10", "s11", "s12", "s13", "s14", "s15", "cc", "memory"

// Draws start..5 on the fast path. Returns 0 when all of them passed, else 1 + the index of
// the draw that did not (its 32 bits in *bits, its layer in *layer).
template <bool kResume>
inline __attribute__((always_inline)) uint32_t fill6_block(Rng* rng, float* eps, uint32_t start,
                                                           uint32_t* bits, uint32_t* layer) {
  uint32_t s0, s1, s1_next, s2, s3, c, slow;
  if constexpr (kResume) {
    __asm__ volatile(GPSPLACE_FILL6_ENTRY GPSPLACE_FILL6_RESUME GPSPLACE_FILL6_DRAWS
                     GPSPLACE_FILL6_OUTPUTS GPSPLACE_FILL6_INPUTS, [start] "r"(start)
                     GPSPLACE_FILL6_CLOBBERS);
  } else {
    (void)start;  // the first block of a step starts at draw 0
    __asm__ volatile(GPSPLACE_FILL6_ENTRY GPSPLACE_FILL6_DRAWS GPSPLACE_FILL6_OUTPUTS
                     GPSPLACE_FILL6_INPUTS GPSPLACE_FILL6_CLOBBERS);
  }
  return slow;
}

// After draw slow - 1 failed the fast test: its slow path, then the block from the next draw.
__attribute__((noinline)) void fill6_finish(Rng* rng, float* eps, uint32_t slow, uint32_t bits,
                                            uint32_t layer) {
  for (;;) {
    eps[slow - 1] = detail::rng_gaussian_slow(rng, static_cast<int32_t>(bits) >> 7, layer);
    if (slow == 6) return;
    slow = fill6_block<true>(rng, eps, slow, &bits, &layer);
    if (slow == 0) return;
  }
}

void gaussian_fill6(Rng* rng, float* eps) {
  uint32_t bits, layer;
  const uint32_t slow = fill6_block<false>(rng, eps, 0, &bits, &layer);
  if (slow != 0) fill6_finish(rng, eps, slow, bits, layer);
}
#undef GPSPLACE_FILL6_CLOBBERS
#undef GPSPLACE_FILL6_INPUTS
#undef GPSPLACE_FILL6_OUTPUTS
#undef GPSPLACE_FILL6_DRAWS
#undef GPSPLACE_FILL6_RESUME
#undef GPSPLACE_FILL6_ENTRY
#undef GPSPLACE_DRAW

// The safety clamp of one joint (the comparisons and selections of the generic loop):
// U = u_i in, setpoint_i out; M = max increment, T = theta_i, LO/HI = joint limits; s30 holds -m.
#define GPSPLACE_CLAMP_JOINT(U, M, T, LO, HI) \
  "vcmp.f32 " U ", " M "\n\t"                 \
  "vmrs APSR_nzcv, fpscr\n\t"                 \
  "it gt\n\t"                                 \
  "vmovgt.f32 " U ", " M "\n\t"               \
  "vneg.f32 s30, " M "\n\t"                   \
  "vcmp.f32 " U ", s30\n\t"                   \
  "vmrs APSR_nzcv, fpscr\n\t"                 \
  "it lt\n\t"                                 \
  "vmovlt.f32 " U ", s30\n\t"                 \
  "vadd.f32 " U ", " T ", " U "\n\t"          \
  "vcmp.f32 " U ", " HI "\n\t"                \
  "vmrs APSR_nzcv, fpscr\n\t"                 \
  "it gt\n\t"                                 \
  "vmovgt.f32 " U ", " HI "\n\t"              \
  "vcmp.f32 " U ", " LO "\n\t"                \
  "vmrs APSR_nzcv, fpscr\n\t"                 \
  "it lt\n\t"                                 \
  "vmovlt.f32 " U ", " LO "\n\t"

// Six columns of K x into s0-s5: x_j..x_j+5 in s6-s11, three columns of K at a time in s12-s29.
#define GPSPLACE_KX_SIX_COLUMNS \
  "vldmia %[x]!, {s6-s11}\n\t" \
  "vldmia %[K]!, {s12-s29}\n\t" \
  "vmla.f32 s0, s12, s6\n\t" \
  "vmla.f32 s1, s13, s6\n\t" \
  "vmla.f32 s2, s14, s6\n\t" \
  "vmla.f32 s3, s15, s6\n\t" \
  "vmla.f32 s4, s16, s6\n\t" \
  "vmla.f32 s5, s17, s6\n\t" \
  "vmla.f32 s0, s18, s7\n\t" \
  "vmla.f32 s1, s19, s7\n\t" \
  "vmla.f32 s2, s20, s7\n\t" \
  "vmla.f32 s3, s21, s7\n\t" \
  "vmla.f32 s4, s22, s7\n\t" \
  "vmla.f32 s5, s23, s7\n\t" \
  "vmla.f32 s0, s24, s8\n\t" \
  "vmla.f32 s1, s25, s8\n\t" \
  "vmla.f32 s2, s26, s8\n\t" \
  "vmla.f32 s3, s27, s8\n\t" \
  "vmla.f32 s4, s28, s8\n\t" \
  "vmla.f32 s5, s29, s8\n\t" \
  "vldmia %[K]!, {s12-s29}\n\t" \
  "vmla.f32 s0, s12, s9\n\t" \
  "vmla.f32 s1, s13, s9\n\t" \
  "vmla.f32 s2, s14, s9\n\t" \
  "vmla.f32 s3, s15, s9\n\t" \
  "vmla.f32 s4, s16, s9\n\t" \
  "vmla.f32 s5, s17, s9\n\t" \
  "vmla.f32 s0, s18, s10\n\t" \
  "vmla.f32 s1, s19, s10\n\t" \
  "vmla.f32 s2, s20, s10\n\t" \
  "vmla.f32 s3, s21, s10\n\t" \
  "vmla.f32 s4, s22, s10\n\t" \
  "vmla.f32 s5, s23, s10\n\t" \
  "vmla.f32 s0, s24, s11\n\t" \
  "vmla.f32 s1, s25, s11\n\t" \
  "vmla.f32 s2, s26, s11\n\t" \
  "vmla.f32 s3, s27, s11\n\t" \
  "vmla.f32 s4, s28, s11\n\t" \
  "vmla.f32 s5, s29, s11\n\t"

// Everything after the noise draws for dU = 6, in one block with the six accumulators in s0-s5:
//   u = k + K x (+ L eps when `noise` is not null), stored to u; then the safety clamp, stored
//   to setpoint and increment = setpoint - theta.
// Each u_i is accumulated as the generic loops do (acc = k_i, then columns j = 0..dX-1, then
// row i of L left to right), hence the same bits. The step block is K (dU x dX column-major),
// k, L (dU x dU row-major), contiguous, so the gain pointer ends at k and k + 6 is L.
//   K x: blocks of six columns (one VLDM of six x entries, two of 18 gains = 3 columns each,
//     36 VMLA), an odd block first and then pairs per loop iteration, then single columns;
//     dX = 30: 5 x 39 + 7 = 202 instructions.
//   L eps: rows i, i+1 are 12 consecutive floats, so three VLDMs of 12 bring all of L (the
//     upper-triangle entries are loaded but unused); 21 VMLA.
//   finiteness of u: z = u_0 - u_0, then z += u_i z for i = 1..5 (one VSUB, five VMLA): z is
//     +0 when every u_i is finite and NaN as soon as one is NaN or Inf (Inf - Inf, Inf * 0 and
//     NaN * 0 are NaN; finite * 0 is +-0 and +0 + -0 = +0 when rounding to nearest). Its bits are
//     returned: 0, or non-zero for an action tvlg_step must refuse; then the clamp runs on a
//     step of 0 and so writes the hold of safety_hold (safety_clamp.hpp), u keeps the NaN.
//   clamp: per joint 4 compare-and-select pairs (VCMP, VMRS, IT, VMOV), a VNEG and the VADD.
uint32_t step6(const float* gain, const float* x, uint32_t dx, const void* noise, const float* eps,
               float* u, const float* theta, const SafetyView* safety, float* increment,
               float* setpoint) {
  uint32_t blocks, rest;
  __asm__ volatile(
      "add %[rest], %[dx], %[dx], lsl #1\n\t"
      "add %[rest], %[K], %[rest], lsl #3\n\t"  // k = gain + 6 dX floats
      "vldmia %[rest], {s0-s5}\n\t"
      "movs %[rest], #6\n\t"
      "udiv %[blocks], %[dx], %[rest]\n\t"
      "mls %[rest], %[blocks], %[rest], %[dx]\n\t"
      "lsrs %[blocks], %[blocks], #1\n\t"  // pairs of blocks; C = an odd block, Z = no pair
      "bcc 1f\n\t"
      GPSPLACE_KX_SIX_COLUMNS  // (VLDM and VMLA leave the flags alone)
      "1:\n\t"
      "beq 2f\n"
      "6:\n\t"
      GPSPLACE_KX_SIX_COLUMNS
      GPSPLACE_KX_SIX_COLUMNS
      "subs %[blocks], %[blocks], #1\n\t"
      "bne 6b\n"
      "2:\n\t"
      "cbz %[rest], 4f\n"
      "3:\n\t"
      "vldmia %[x]!, {s6}\n\t"
      "vldmia %[K]!, {s12-s17}\n\t"
      "vmla.f32 s0, s12, s6\n\t"
      "vmla.f32 s1, s13, s6\n\t"
      "vmla.f32 s2, s14, s6\n\t"
      "vmla.f32 s3, s15, s6\n\t"
      "vmla.f32 s4, s16, s6\n\t"
      "vmla.f32 s5, s17, s6\n\t"
      "subs %[rest], %[rest], #1\n\t"
      "bne 3b\n"
      "4:\n\t"
      "cbz %[noise], 5f\n\t"
      "adds %[K], %[K], #24\n\t"  // L = k + 6
      "vldmia %[e], {s6-s11}\n\t"
      "vldmia %[K]!, {s12-s23}\n\t"  // rows 0 and 1
      "vmla.f32 s0, s12, s6\n\t"
      "vmla.f32 s1, s18, s6\n\t"
      "vmla.f32 s1, s19, s7\n\t"
      "vldmia %[K]!, {s12-s23}\n\t"  // rows 2 and 3
      "vmla.f32 s2, s12, s6\n\t"
      "vmla.f32 s2, s13, s7\n\t"
      "vmla.f32 s2, s14, s8\n\t"
      "vmla.f32 s3, s18, s6\n\t"
      "vmla.f32 s3, s19, s7\n\t"
      "vmla.f32 s3, s20, s8\n\t"
      "vmla.f32 s3, s21, s9\n\t"
      "vldmia %[K]!, {s12-s23}\n\t"  // rows 4 and 5
      "vmla.f32 s4, s12, s6\n\t"
      "vmla.f32 s4, s13, s7\n\t"
      "vmla.f32 s4, s14, s8\n\t"
      "vmla.f32 s4, s15, s9\n\t"
      "vmla.f32 s4, s16, s10\n\t"
      "vmla.f32 s5, s18, s6\n\t"
      "vmla.f32 s5, s19, s7\n\t"
      "vmla.f32 s5, s20, s8\n\t"
      "vmla.f32 s5, s21, s9\n\t"
      "vmla.f32 s5, s22, s10\n\t"
      "vmla.f32 s5, s23, s11\n"
      "5:\n\t"
      "vstmia %[u], {s0-s5}\n\t"
      "vsub.f32 s31, s0, s0\n\t"
      "vmla.f32 s31, s1, s31\n\t"
      "vmla.f32 s31, s2, s31\n\t"
      "vmla.f32 s31, s3, s31\n\t"
      "vmla.f32 s31, s4, s31\n\t"
      "vmla.f32 s31, s5, s31\n\t"
      "vmov %[rest], s31\n\t"
      "cbz %[rest], 7f\n\t"
      "movs %[blocks], #0\n\t"  // not finite: the step becomes 0, so the clamp writes the hold
      "vmov s0, %[blocks]\n\t"
      "vmov s1, %[blocks]\n\t"
      "vmov s2, %[blocks]\n\t"
      "vmov s3, %[blocks]\n\t"
      "vmov s4, %[blocks]\n\t"
      "vmov s5, %[blocks]\n"
      "7:\n\t"
      "ldrd %[K], %[x], [%[safety], %[lower_offset]]\n\t"  // lower, upper
      "ldr %[blocks], [%[safety], %[increment_offset]]\n\t"
      "vldmia %[blocks], {s6-s11}\n\t"
      "vldmia %[theta], {s12-s17}\n\t"
      "vldmia %[K], {s18-s23}\n\t"
      "vldmia %[x], {s24-s29}\n\t"
      GPSPLACE_CLAMP_JOINT("s0", "s6", "s12", "s18", "s24")
      GPSPLACE_CLAMP_JOINT("s1", "s7", "s13", "s19", "s25")
      GPSPLACE_CLAMP_JOINT("s2", "s8", "s14", "s20", "s26")
      GPSPLACE_CLAMP_JOINT("s3", "s9", "s15", "s21", "s27")
      GPSPLACE_CLAMP_JOINT("s4", "s10", "s16", "s22", "s28")
      GPSPLACE_CLAMP_JOINT("s5", "s11", "s17", "s23", "s29")
      "vstmia %[sp], {s0-s5}\n\t"
      "vsub.f32 s0, s0, s12\n\t"
      "vsub.f32 s1, s1, s13\n\t"
      "vsub.f32 s2, s2, s14\n\t"
      "vsub.f32 s3, s3, s15\n\t"
      "vsub.f32 s4, s4, s16\n\t"
      "vsub.f32 s5, s5, s17\n\t"
      "vstmia %[inc], {s0-s5}\n\t"
      : [K] "+&l"(gain), [x] "+&r"(x), [blocks] "=&r"(blocks), [rest] "=&l"(rest)
      : [dx] "r"(dx), [noise] "l"(noise), [e] "r"(eps), [u] "r"(u), [theta] "r"(theta),
        [safety] "r"(safety), [inc] "r"(increment), [sp] "r"(setpoint),
        [lower_offset] "n"(offsetof(SafetyView, lower)),
        [increment_offset] "n"(offsetof(SafetyView, max_increment))
      : "s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11", "s12", "s13",
        "s14", "s15", "s16", "s17", "s18", "s19", "s20", "s21", "s22", "s23", "s24", "s25", "s26",
        "s27", "s28", "s29", "s30", "s31", "cc", "memory");
  return rest;
}
#undef GPSPLACE_CLAMP_JOINT
#endif  // GPSPLACE_ARM_VFP

}  // namespace

size_t runtime_arena_bytes(const BlobView& blob) {
  return kArenaAlignmentSlack + arena_float_bytes(blob.tvlg.state_dim) +
         2 * arena_float_bytes(blob.tvlg.action_dim);
}

Status tvlg_workspace_init(const BlobView& blob, Arena* arena, TvlgWorkspace* workspace) {
  if (arena == nullptr || workspace == nullptr) return Status::kNullArgument;
  const uint32_t dx = blob.tvlg.state_dim, du = blob.tvlg.action_dim;
  float* x = arena_alloc_floats(arena, dx);
  float* eps = arena_alloc_floats(arena, du);
  float* u = arena_alloc_floats(arena, du);
  if (x == nullptr || eps == nullptr || u == nullptr) return Status::kArenaTooSmall;
  workspace->state_dim = dx;
  workspace->action_dim = du;
  workspace->x = x;
  workspace->eps = eps;
  workspace->u = u;
  return Status::kOk;
}

namespace {

// tvlg_step for any dU after the argument checks (out of line, so that the dU = 6 path of the
// target keeps its registers).
__attribute__((noinline)) Status step_generic(const BlobView& blob, const TvlgWorkspace& workspace,
                                              uint32_t condition, uint32_t t, const float* x,
                                              const float* theta, Rng* noise, float* increment,
                                              float* setpoint) {
  const TvlgView& tvlg = blob.tvlg;
  const uint32_t dx = tvlg.state_dim, du = tvlg.action_dim;
  const float* gain = tvlg_step_block(tvlg, condition, t);
  const float* offset = gain + du * dx;
  const float* chol = offset + du;
  float* u = workspace.u;
  float* eps = workspace.eps;

  if (noise != nullptr) {
    rng_gaussian_fill(noise, eps, du);
  } else {
    for (uint32_t i = 0; i < du; ++i) eps[i] = 0.0f;
  }
  affine_generic(gain, offset, x, dx, du, u);
  if (noise != nullptr) {
    // u += L eps, L lower triangular (row i has entries 0..i).
    for (uint32_t i = 0; i < du; ++i) {
      const float* row = chol + i * du;
      float acc = u[i];
      for (uint32_t l = 0; l <= i; ++l) acc = mac(acc, row[l], eps[l]);
      u[i] = acc;
    }
  }

  // Safety: the increment first, then the absolute position (eq. 6 plus the safety section);
  // a NaN or Inf in u is refused with the hold.
  return safety_clamp(blob.safety, u, theta, du, increment, setpoint);
}

}  // namespace

Status tvlg_step(const BlobView& blob, TvlgWorkspace* workspace, uint32_t condition, uint32_t t,
                 const float* x, const float* theta, Rng* noise, float* increment,
                 float* setpoint) {
  if (workspace == nullptr || x == nullptr || theta == nullptr || increment == nullptr ||
      setpoint == nullptr) {
    return Status::kNullArgument;
  }
  const TvlgView& tvlg = blob.tvlg;
  if (condition >= tvlg.conditions) return Status::kConditionOutOfRange;
  if (t >= tvlg.horizon) return Status::kTimeOutOfRange;
#ifdef GPSPLACE_ARM_VFP
  if (tvlg.action_dim == 6) {
    const float* gain = tvlg_step_block(tvlg, condition, t);
    float* eps = workspace->eps;
    if (noise != nullptr) {
      gaussian_fill6(noise, eps);
    } else {
      for (uint32_t i = 0; i < 6; ++i) eps[i] = 0.0f;
    }
    const uint32_t non_finite = step6(gain, x, tvlg.state_dim, noise, eps, workspace->u, theta,
                                      &blob.safety, increment, setpoint);
    return non_finite != 0 ? Status::kNonFiniteAction : Status::kOk;  // step6 wrote the hold
  }
#endif
  return step_generic(blob, *workspace, condition, t, x, theta, noise, increment, setpoint);
}

}  // namespace gpsplace
