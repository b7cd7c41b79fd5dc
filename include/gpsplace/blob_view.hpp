#pragma once
// Loading a parameter blob (format in blob.hpp): `blob_load` validates every field once and
// fills a BlobView of typed, zero-copy pointers into the blob bytes. After a successful load
// the executor trusts the view and runs without checks; the bytes must stay alive and
// unchanged for as long as the view is used (flash, or a buffer the caller owns).
#include <stddef.h>
#include <stdint.h>

#include "gpsplace/blob.hpp"
#include "gpsplace/cnn.hpp"
#include "gpsplace/limits.hpp"
#include "gpsplace/status.hpp"

namespace gpsplace {

struct SectionInfo {
  uint32_t type;
  uint32_t offset;  // bytes from the start of the blob
  uint32_t length;  // bytes
};

// TVLG controllers for M conditions over T steps; see blob.hpp for the step-block layout.
struct TvlgView {
  uint32_t conditions;  // M
  uint32_t horizon;     // T
  uint32_t state_dim;   // dX
  uint32_t action_dim;  // dU
  const float* steps;   // M*T step blocks of tvlg_step_floats(dX, dU) floats, in the blob
};

struct SafetyView {
  uint32_t joints;
  const float* lower;          // rad
  const float* upper;          // rad
  const float* max_increment;  // rad per control step
};

struct StateLayoutView {
  uint32_t joints;             // n
  uint32_t points;             // P
  uint32_t state_dim;          // 2n + 6P
  const float* point_offsets;  // P x 3, m, tool-flange frame
};

struct ConditionView {
  uint32_t conditions;  // M; 0 when the blob has no metadata section
  uint32_t points;      // P
  uint32_t horizon;     // T
  const float* records; // M records of 3P target coordinates (m) + 1 attitude about z (rad)
};

struct BlobView {
  const uint8_t* bytes;
  uint32_t total_size;
  uint16_t format_version;
  uint32_t flags;
  uint32_t section_count;
  SectionInfo sections[kMaxSections];
  TvlgView tvlg;
  SafetyView safety;
  StateLayoutView layout;
  ConditionView metadata;
  // The CNN policy with its observation normalisation attached (validated, ready for
  // cnn_prepare), when the blob has the two CNN sections; zeroed otherwise.
  bool has_cnn;
  CnnModelView cnn;
};

// Where validation failed: the status, the byte offset in the blob of the offending field and
// its name (a static string such as "tvlg.L_t diagonal").
struct BlobError {
  Status status;
  uint32_t offset;
  const char* field;
};

// Validates `capacity` bytes at `bytes` (which must be 4-byte aligned; the blob may be shorter
// than the buffer, header.total_size says how long it is) and fills `view`. `error` may be
// null. On failure `view` is left zeroed.
Status blob_load(const uint8_t* bytes, size_t capacity, BlobView* view, BlobError* error);

// The step block of condition c at time t (both in range: checked by the caller).
inline const float* tvlg_step_block(const TvlgView& tvlg, uint32_t condition, uint32_t t) {
  return tvlg.steps + (static_cast<size_t>(condition) * tvlg.horizon + t) *
                          tvlg_step_floats(tvlg.state_dim, tvlg.action_dim);
}

}  // namespace gpsplace
