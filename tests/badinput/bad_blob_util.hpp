#pragma once
// Helpers of the crafted bad-blob tests: the base blob, exact-size loading and the check that a
// blob is rejected with the expected status, byte offset and field.
//
// The base blob is fuzzinput::small_spec(2, 3, 2, 1): M = 2, T = 3, n = dU = 2, P = 1, dX = 10.
// Its layout (checked by BadBlobs.BaseLayout):
//   header 0..32, table 32..96 (4 entries),
//   tvlg 96..736 (16 + 2*3*26*4), safety 736..776, layout 784..812, metadata 816..864.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "fuzz_inputs.hpp"
#include "gpsplace/blob.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/status.hpp"

namespace gpsplace::badinput {

using fuzzinput::Section;
using Bytes = std::vector<uint8_t>;

constexpr uint32_t kTvlg = 96, kSafety = 736, kLayout = 784, kMeta = 816, kTotal = 864;
constexpr uint32_t kStepFloats = 26;  // dU*dX + dU + dU*dU = 20 + 2 + 4
constexpr int kAny = -1;              // offset not checked

inline Bytes base_blob() { return host::write_blob(fuzzinput::small_spec(2, 3, 2, 1, 7)); }

// Loads `bytes[0, capacity)` from an exact-size heap copy, freed on return: the pointers of
// *view_out dangle, so only its scalar fields (dimensions, has_cnn) may be read.
inline Status load(const Bytes& bytes, size_t capacity, BlobError* error, BlobView* view_out = nullptr) {
  std::unique_ptr<uint8_t[]> copy(new uint8_t[capacity == 0 ? 1 : capacity]);
  if (capacity != 0) std::memcpy(copy.get(), bytes.data(), capacity);
  BlobView view;
  const Status st = blob_load(copy.get(), capacity, &view, error);
  if (view_out != nullptr) *view_out = view;
  return st;
}

struct Expect {
  Status status;
  int offset;         // kAny: not checked
  const char* field;  // substring of BlobError::field; "" not checked
};

inline int g_crafted = 0;  // crafted inputs checked in this process

inline void expect_rejected(const std::string& name, const Bytes& bytes, size_t capacity, const Expect& want) {
  ++g_crafted;
  BlobError error{};
  BlobView view;
  const Status st = load(bytes, capacity, &error, &view);
  EXPECT_EQ(status_name(st), std::string(status_name(want.status))) << name;
  EXPECT_EQ(error.status, st) << name;
  if (want.offset != kAny) {
    EXPECT_EQ(error.offset, static_cast<uint32_t>(want.offset)) << name;
  }
  ASSERT_NE(error.field, nullptr) << name;
  EXPECT_NE(std::string(error.field).find(want.field), std::string::npos)
      << name << ": field '" << error.field << "', want '" << want.field << "'";
  // A rejected blob leaves the view zeroed: nothing half-loaded can be executed.
  const BlobView zero{};
  EXPECT_EQ(view.bytes, zero.bytes) << name;
  EXPECT_EQ(view.tvlg.steps, nullptr) << name;
}

inline void expect_rejected(const std::string& name, const Bytes& bytes, const Expect& want) {
  expect_rejected(name, bytes, bytes.size(), want);
}

inline Bytes with_u32(Bytes b, uint32_t at, uint32_t v, bool reseal = true) {
  write_u32_le(b.data() + at, v);
  if (reseal) fuzzinput::reseal(&b);
  return b;
}
inline Bytes with_u16(Bytes b, uint32_t at, uint16_t v, bool reseal = true) {
  write_u16_le(b.data() + at, v);
  if (reseal) fuzzinput::reseal(&b);
  return b;
}
inline Bytes with_float(Bytes b, uint32_t at, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, 4);
  return with_u32(std::move(b), at, bits);
}
inline uint32_t entry(uint32_t index, uint32_t field) { return section_entry_offset(index) + field; }

inline const float kNaN = std::numeric_limits<float>::quiet_NaN();
inline const float kInf = std::numeric_limits<float>::infinity();

}  // namespace gpsplace::badinput
