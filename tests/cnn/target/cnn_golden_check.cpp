// CNN golden check (cnn_golden_check.hpp). Per golden network (Table I's, and its soft-argmax
// variant) and sample:
//   * float runtime action == the host runtime's action, bit for bit (same source, IEEE float,
//     -ffp-contract=off on every target), and within 1e-5 relative of libtorch's action;
//   * int8 runtime action == the host integer reference's action, bit for bit.
#include "cnn_golden_check.hpp"

#include <string.h>

#include "cnn_golden_vectors.hpp"
#include "gpsplace/cnn.hpp"

namespace gpsplace {
namespace {

alignas(16) uint8_t g_arena[kCnnGoldenArenaBytes];

void say(void (*log)(const char*), const char* line) {
  if (log != nullptr) log(line);
}

float abs_f(float v) { return v < 0.0f ? -v : v; }

bool prepare(const uint8_t* section, uint32_t length, CnnModelView* model, CnnWorkspace* ws) {
  ObservationNormalisationView norm;
  if (validate_cnn_section(section, length, model) != CnnStatus::kOk) return false;
  if (validate_observation_normalisation_section(kCnnGoldenNormalisationSection,
                                                 sizeof(kCnnGoldenNormalisationSection),
                                                 &norm) != CnnStatus::kOk) {
    return false;
  }
  if (cnn_attach_normalisation(model, norm) != CnnStatus::kOk) return false;
  if (cnn_arena_bytes(*model) > sizeof(g_arena)) return false;
  return cnn_prepare(*model, g_arena, sizeof(g_arena), ws) == CnnStatus::kOk;
}

}  // namespace

CnnGoldenResult cnn_golden_run(void (*log)(const char* line)) {
  CnnGoldenResult r{0, 0};
  const uint32_t A = kCnnGoldenActionDim;
  for (uint32_t k = 0; k < kCnnGoldenModelCount; ++k) {
    const CnnGoldenModel& golden = kCnnGoldenModels[k];
    for (uint32_t format = 0; format < 2; ++format) {
      const bool is_float = format == 0;
      CnnModelView model;
      CnnWorkspace ws;
      ++r.checks;
      const bool ok = is_float ? prepare(golden.float_section, golden.float_bytes, &model, &ws)
                               : prepare(golden.int8_section, golden.int8_bytes, &model, &ws);
      if (!ok) {
        ++r.failures;
        say(log, golden.name);
        say(log, is_float ? "cnn golden: float section rejected" : "cnn golden: int8 section rejected");
        continue;
      }
      for (uint32_t s = 0; s < kCnnGoldenSamples; ++s) {
        const CnnImage image{kCnnGoldenImages + s * kCnnGoldenImageBytes, kCnnGoldenImageHeight,
                             kCnnGoldenImageWidth, kCnnGoldenImageChannels};
        float action[kCnnGoldenActionDim];
        ++r.checks;
        if (cnn_infer(model, ws, image, kCnnGoldenJoints + s * kCnnGoldenJointDim, action) !=
            CnnStatus::kOk) {
          ++r.failures;
          say(log, golden.name);
          say(log, "cnn golden: cnn_infer failed");
          continue;
        }
        const uint32_t* expected_bits =
            is_float ? golden.float_action_bits + s * A : golden.int8_action_bits + s * A;
        ++r.checks;
        if (memcmp(action, expected_bits, sizeof(action)) != 0) {
          ++r.failures;
          say(log, golden.name);
          say(log, is_float ? "cnn golden: float action differs from the host runtime's bits"
                            : "cnn golden: int8 action differs from the integer reference");
        }
        if (is_float) {
          float err = 0.0f, mag = 0.0f;
          for (uint32_t i = 0; i < A; ++i) {
            const float t = golden.torch_actions[s * A + i];
            const float e = abs_f(action[i] - t);
            err = e > err ? e : err;
            mag = abs_f(t) > mag ? abs_f(t) : mag;
          }
          ++r.checks;
          if (!(err <= 1e-5f * mag)) {
            ++r.failures;
            say(log, golden.name);
            say(log, "cnn golden: float action differs from libtorch by more than 1e-5 relative");
          }
        }
      }
    }
  }
  say(log, r.failures == 0 ? "cnn golden: all checks passed" : "cnn golden: FAILED");
  return r;
}

}  // namespace gpsplace
