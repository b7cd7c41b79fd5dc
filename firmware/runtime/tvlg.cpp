// TVLG executor (tvlg.hpp).
//
// Bit identity: every multiply-accumulate is acc = acc + a*b with the product rounded first.
// On the Cortex-M4F that is exactly what VMLA.F32 computes (a chained, not fused, multiply-
// accumulate), so the target uses it: GCC does not emit VMLA for cortex-m4 by itself, and
// without it K x costs ~21 instructions per column of K instead of ~8. The host uses the
// plain C expression, compiled with -ffp-contract=off.
#include "gpsplace/tvlg.hpp"

#include <string.h>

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
// u = k + K x for dU = 6 (the UR10): six accumulators stay in s0-s5 while x is swept two
// columns at a time (VLDM of 2 x entries and 12 gains, 12 VMLA). Same operation order as
// affine_generic, hence the same bits.
void affine6(const float* gain, const float* offset, const float* x, uint32_t dx, float* u) {
  uint32_t pairs = dx >> 1;
  const uint32_t odd = dx & 1u;
  __asm__ volatile(
      "vldmia %[k], {s0-s5}\n\t"
      "cmp %[pairs], #0\n\t"
      "beq 2f\n"
      "1:\n\t"
      "vldmia %[x]!, {s6-s7}\n\t"
      "vldmia %[K]!, {s8-s19}\n\t"
      "vmla.f32 s0, s8, s6\n\t"
      "vmla.f32 s1, s9, s6\n\t"
      "vmla.f32 s2, s10, s6\n\t"
      "vmla.f32 s3, s11, s6\n\t"
      "vmla.f32 s4, s12, s6\n\t"
      "vmla.f32 s5, s13, s6\n\t"
      "vmla.f32 s0, s14, s7\n\t"
      "vmla.f32 s1, s15, s7\n\t"
      "vmla.f32 s2, s16, s7\n\t"
      "vmla.f32 s3, s17, s7\n\t"
      "vmla.f32 s4, s18, s7\n\t"
      "vmla.f32 s5, s19, s7\n\t"
      "subs %[pairs], %[pairs], #1\n\t"
      "bne 1b\n"
      "2:\n\t"
      "cmp %[odd], #0\n\t"
      "beq 3f\n\t"
      "vldmia %[x]!, {s6}\n\t"
      "vldmia %[K]!, {s8-s13}\n\t"
      "vmla.f32 s0, s8, s6\n\t"
      "vmla.f32 s1, s9, s6\n\t"
      "vmla.f32 s2, s10, s6\n\t"
      "vmla.f32 s3, s11, s6\n\t"
      "vmla.f32 s4, s12, s6\n\t"
      "vmla.f32 s5, s13, s6\n"
      "3:\n\t"
      "vstmia %[u], {s0-s5}\n\t"
      : [K] "+r"(gain), [x] "+r"(x), [pairs] "+r"(pairs)
      : [k] "r"(offset), [u] "r"(u), [odd] "r"(odd)
      : "s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11", "s12", "s13",
        "s14", "s15", "s16", "s17", "s18", "s19", "cc", "memory");
}

// u += L eps for dU = 6, L lower triangular row-major: row i is loaded with one VLDM of its
// i+1 entries and accumulated left to right, as in the generic loop.
void add_noise6(const float* chol, const float* eps, float* u) {
  __asm__ volatile(
      "vldmia %[u], {s0-s5}\n\t"
      "vldmia %[e], {s6-s11}\n\t"
      "vldmia %[L], {s12}\n\t"
      "vmla.f32 s0, s12, s6\n\t"
      "add r12, %[L], #24\n\t"
      "vldmia r12, {s12-s13}\n\t"
      "vmla.f32 s1, s12, s6\n\t"
      "vmla.f32 s1, s13, s7\n\t"
      "add r12, %[L], #48\n\t"
      "vldmia r12, {s12-s14}\n\t"
      "vmla.f32 s2, s12, s6\n\t"
      "vmla.f32 s2, s13, s7\n\t"
      "vmla.f32 s2, s14, s8\n\t"
      "add r12, %[L], #72\n\t"
      "vldmia r12, {s12-s15}\n\t"
      "vmla.f32 s3, s12, s6\n\t"
      "vmla.f32 s3, s13, s7\n\t"
      "vmla.f32 s3, s14, s8\n\t"
      "vmla.f32 s3, s15, s9\n\t"
      "add r12, %[L], #96\n\t"
      "vldmia r12, {s12-s16}\n\t"
      "vmla.f32 s4, s12, s6\n\t"
      "vmla.f32 s4, s13, s7\n\t"
      "vmla.f32 s4, s14, s8\n\t"
      "vmla.f32 s4, s15, s9\n\t"
      "vmla.f32 s4, s16, s10\n\t"
      "add r12, %[L], #120\n\t"
      "vldmia r12, {s12-s17}\n\t"
      "vmla.f32 s5, s12, s6\n\t"
      "vmla.f32 s5, s13, s7\n\t"
      "vmla.f32 s5, s14, s8\n\t"
      "vmla.f32 s5, s15, s9\n\t"
      "vmla.f32 s5, s16, s10\n\t"
      "vmla.f32 s5, s17, s11\n\t"
      "vstmia %[u], {s0-s5}\n\t"
      :
      : [L] "r"(chol), [e] "r"(eps), [u] "r"(u)
      : "r12", "s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11", "s12",
        "s13", "s14", "s15", "s16", "s17", "memory");
}

// The safety clamp of tvlg_step for six joints, unrolled: per joint two compares against
// +-m, the add of theta, two compares against the limits (same comparisons and selections as
// the C loop), then increment = setpoint - theta.
#define GPSPLACE_CLAMP_JOINT(U, M, T, LO, HI)        \
  "vcmp.f32 " U ", " M "\n\t"                        \
  "vmrs APSR_nzcv, fpscr\n\t"                        \
  "it gt\n\t"                                        \
  "vmovgt.f32 " U ", " M "\n\t"                      \
  "vneg.f32 s30, " M "\n\t"                          \
  "vcmp.f32 " U ", s30\n\t"                          \
  "vmrs APSR_nzcv, fpscr\n\t"                        \
  "it lt\n\t"                                        \
  "vmovlt.f32 " U ", s30\n\t"                        \
  "vadd.f32 " U ", " T ", " U "\n\t"                 \
  "vcmp.f32 " U ", " HI "\n\t"                       \
  "vmrs APSR_nzcv, fpscr\n\t"                        \
  "it gt\n\t"                                        \
  "vmovgt.f32 " U ", " HI "\n\t"                     \
  "vcmp.f32 " U ", " LO "\n\t"                       \
  "vmrs APSR_nzcv, fpscr\n\t"                        \
  "it lt\n\t"                                        \
  "vmovlt.f32 " U ", " LO "\n\t"

void clamp6(const float* u, const float* theta, const SafetyView& safety, float* increment,
            float* setpoint) {
  __asm__ volatile(
      "vldmia %[u], {s0-s5}\n\t"
      "vldmia %[m], {s6-s11}\n\t"
      "vldmia %[t], {s12-s17}\n\t"
      "vldmia %[lo], {s18-s23}\n\t"
      "vldmia %[hi], {s24-s29}\n\t"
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
      :
      : [u] "r"(u), [m] "r"(safety.max_increment), [t] "r"(theta), [lo] "r"(safety.lower),
        [hi] "r"(safety.upper), [sp] "r"(setpoint), [inc] "r"(increment)
      : "s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8", "s9", "s10", "s11", "s12", "s13",
        "s14", "s15", "s16", "s17", "s18", "s19", "s20", "s21", "s22", "s23", "s24", "s25", "s26",
        "s27", "s28", "s29", "s30", "cc", "memory");
}
#undef GPSPLACE_CLAMP_JOINT
#endif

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
  const uint32_t dx = tvlg.state_dim, du = tvlg.action_dim;
  const float* gain = tvlg_step_block(tvlg, condition, t);
  const float* offset = gain + du * dx;
  const float* chol = offset + du;
  float* u = workspace->u;
  float* eps = workspace->eps;

  if (noise != nullptr) {
    rng_gaussian_fill(noise, eps, du);
  } else {
    for (uint32_t i = 0; i < du; ++i) eps[i] = 0.0f;
  }

#ifdef GPSPLACE_ARM_VFP
  if (du == 6) {
    affine6(gain, offset, x, dx, u);
    if (noise != nullptr) add_noise6(chol, eps, u);
    clamp6(u, theta, blob.safety, increment, setpoint);
    return Status::kOk;
  }
#endif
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

  // Safety: the increment first, then the absolute position (eq. 6 plus the safety section).
  const SafetyView& safety = blob.safety;
  for (uint32_t i = 0; i < du; ++i) {
    const float m = safety.max_increment[i];
    float step = u[i];
    step = step > m ? m : step;
    step = step < -m ? -m : step;
    float target = theta[i] + step;
    target = target > safety.upper[i] ? safety.upper[i] : target;
    target = target < safety.lower[i] ? safety.lower[i] : target;
    setpoint[i] = target;
    increment[i] = target - theta[i];
  }
  return Status::kOk;
}

}  // namespace gpsplace
