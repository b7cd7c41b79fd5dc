// Blob encoder and loader: round trip and one rejection per failure mode.
#include <string.h>

#include "cases.hpp"
#include "check.hpp"
#include "fixtures.hpp"
#include "gpsplace/blob.hpp"
#include "gpsplace/blob_view.hpp"
#include "gpsplace/crc32.hpp"

namespace gpsplace::testing {
namespace {

Fixture g_fixture;
alignas(16) uint8_t g_valid[kFixtureMaxBlobBytes];
alignas(16) uint8_t g_work[kFixtureMaxBlobBytes + 16];
size_t g_size = 0;

// Builds the UR10 fixture blob into g_valid and a copy in g_work.
bool prepare() {
  if (!make_fixture(kUr10Dims, 7, &g_fixture)) return false;
  g_size = encode_fixture(g_fixture, g_valid, sizeof g_valid);
  memcpy(g_work, g_valid, g_size);
  return g_size != 0;
}

void reset_work() { memcpy(g_work, g_valid, g_size); }

uint32_t entry(uint32_t index, uint32_t field) { return section_entry_offset(index) + field; }
uint32_t section_offset(uint32_t index) { return read_u32_le(g_work + entry(index, entry_offset::kOffset)); }

// Patches a u32 of the work copy, re-seals the CRC and loads it.
Status load_patched(uint32_t offset, uint32_t value) {
  write_u32_le(g_work + offset, value);
  blob_reseal(g_work, g_size);
  BlobView view;
  return blob_load(g_work, g_size, &view, nullptr);
}

Status load_work(size_t capacity) {
  BlobView view;
  return blob_load(g_work, capacity, &view, nullptr);
}

// Encodes the (modified) fixture into g_work and loads it.
Status load_fixture() {
  const size_t size = encode_fixture(g_fixture, g_work, sizeof g_work);
  if (size == 0) return Status::kArenaTooSmall;
  BlobView view;
  return blob_load(g_work, size, &view, nullptr);
}

}  // namespace

void crc32_matches_reference_vector() {
  const uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  GP_CHECK(crc32_update(0, text, 9) == 0xCBF43926u);
  GP_CHECK(crc32_update(crc32_update(0, text, 4), text + 4, 5) == 0xCBF43926u);
  GP_CHECK(crc32_update(0, text, 0) == 0u);
}

void blob_round_trip_preserves_every_field() {
  GP_CHECK(prepare());
  GP_CHECK(g_size == blob_encoded_size(g_fixture.contents));
  GP_CHECK(g_size % 16 == 0);
  BlobView v;
  BlobError error;
  GP_CHECK_STATUS(blob_load(g_valid, g_size, &v, &error), Status::kOk);
  GP_CHECK(v.total_size == g_size);
  GP_CHECK(v.format_version == kBlobFormatVersion);
  GP_CHECK(v.section_count == 4);
  GP_CHECK(v.tvlg.conditions == 4 && v.tvlg.horizon == 20);
  GP_CHECK(v.tvlg.state_dim == 30 && v.tvlg.action_dim == 6);
  // Zero copy: the views point into the blob bytes.
  GP_CHECK(reinterpret_cast<const uint8_t*>(v.tvlg.steps) > g_valid &&
           reinterpret_cast<const uint8_t*>(v.tvlg.steps) < g_valid + g_size);
  const size_t floats = 4u * 20u * tvlg_step_floats(30, 6);
  GP_CHECK(memcmp(v.tvlg.steps, g_fixture.steps, 4 * floats) == 0);
  GP_CHECK(v.safety.joints == 6);
  GP_CHECK(memcmp(v.safety.lower, g_fixture.lower, 24) == 0);
  GP_CHECK(memcmp(v.safety.upper, g_fixture.upper, 24) == 0);
  GP_CHECK(memcmp(v.safety.max_increment, g_fixture.max_increment, 24) == 0);
  GP_CHECK(v.layout.joints == 6 && v.layout.points == 3 && v.layout.state_dim == 30);
  GP_CHECK(memcmp(v.layout.point_offsets, g_fixture.point_offsets, 36) == 0);
  GP_CHECK(v.metadata.conditions == 4 && v.metadata.points == 3 && v.metadata.horizon == 20);
  GP_CHECK(memcmp(v.metadata.records, g_fixture.records, 4 * 4 * 10) == 0);
  for (uint32_t i = 0; i < v.section_count; ++i) GP_CHECK(v.sections[i].offset % 16 == 0);
  // A buffer larger than the blob is fine: total_size says where it ends.
  GP_CHECK_STATUS(blob_load(g_valid, sizeof g_valid, &v, nullptr), Status::kOk);
}

void blob_rejects_container_errors() {
  GP_CHECK(prepare());
  BlobView v;
  GP_CHECK_STATUS(blob_load(nullptr, g_size, &v, nullptr), Status::kNullArgument);
  GP_CHECK_STATUS(load_work(16), Status::kTruncated);
  GP_CHECK_STATUS(load_work(g_size - 1), Status::kTruncated);
  memcpy(g_work + 1, g_valid, g_size);
  GP_CHECK_STATUS(blob_load(g_work + 1, g_size, &v, nullptr), Status::kMisalignedBuffer);
  reset_work();
  g_work[0] ^= 0x01;
  GP_CHECK_STATUS(load_work(g_size), Status::kBadMagic);
  reset_work();
  g_work[g_size / 2] ^= 0x10;  // a payload bit, CRC not updated
  GP_CHECK_STATUS(load_work(g_size), Status::kBadCrc);
  reset_work();
  g_work[header_offset::kCrc] ^= 0x80;
  GP_CHECK_STATUS(load_work(g_size), Status::kBadCrc);
  reset_work();
  write_u16_le(g_work + header_offset::kVersion, 2);
  blob_reseal(g_work, g_size);
  GP_CHECK_STATUS(load_work(g_size), Status::kUnsupportedVersion);
  reset_work();
  write_u16_le(g_work + header_offset::kHeaderSize, 48);
  blob_reseal(g_work, g_size);
  GP_CHECK_STATUS(load_work(g_size), Status::kBadHeaderSize);
  reset_work();
  GP_CHECK_STATUS(load_patched(header_offset::kTotalSize, 8), Status::kBadHeaderSize);
  reset_work();
  GP_CHECK_STATUS(load_patched(header_offset::kTotalSize, static_cast<uint32_t>(g_size) + 16), Status::kTruncated);
  reset_work();
  GP_CHECK_STATUS(load_patched(header_offset::kTotalSize, 0x7ffffff0u), Status::kDimensionTooLarge);
  reset_work();
  GP_CHECK_STATUS(load_patched(header_offset::kFlags, 1), Status::kUnknownFlags);
  reset_work();
  GP_CHECK_STATUS(load_patched(header_offset::kReserved + 4, 7), Status::kReservedNotZero);
}

void blob_rejects_section_table_errors() {
  GP_CHECK(prepare());
  GP_CHECK_STATUS(load_patched(header_offset::kSectionCount, 0), Status::kMissingSection);
  reset_work();
  GP_CHECK_STATUS(load_patched(header_offset::kSectionCount, kMaxSections + 1), Status::kTooManySections);
  reset_work();
  write_u32_le(g_work + header_offset::kTotalSize, 64);  // table of 4 entries ends at 96
  GP_CHECK_STATUS(load_patched(header_offset::kSectionCount, 4), Status::kSectionTableOutOfRange);
  reset_work();
  GP_CHECK_STATUS(load_patched(entry(0, entry_offset::kOffset), section_offset(0) + 4), Status::kSectionMisaligned);
  reset_work();
  GP_CHECK_STATUS(load_patched(entry(1, entry_offset::kLength), 0xfffffff0u), Status::kSectionOutOfRange);
  reset_work();
  GP_CHECK_STATUS(load_patched(entry(1, entry_offset::kOffset), 0xfffffff0u), Status::kSectionOutOfRange);
  reset_work();
  GP_CHECK_STATUS(load_patched(entry(1, entry_offset::kOffset), section_offset(0)), Status::kSectionOverlap);
  reset_work();
  GP_CHECK_STATUS(load_patched(entry(0, entry_offset::kOffset), 48), Status::kSectionOverlap);  // in the table
  reset_work();
  GP_CHECK_STATUS(load_patched(entry(2, entry_offset::kType), 99), Status::kUnknownSectionType);
  reset_work();
  GP_CHECK_STATUS(load_patched(entry(3, entry_offset::kType), kSectionCnnPolicy), Status::kCnnSectionInvalid);
  reset_work();
  GP_CHECK_STATUS(load_patched(entry(3, entry_offset::kType), kSectionTvlgController), Status::kDuplicateSection);
  reset_work();
  GP_CHECK_STATUS(load_patched(entry(3, entry_offset::kReserved), 1), Status::kReservedNotZero);
  // Without safety limits the blob is incomplete.
  const float* lower = g_fixture.contents.lower;
  g_fixture.contents.lower = nullptr;
  GP_CHECK_STATUS(load_fixture(), Status::kMissingSection);
  g_fixture.contents.lower = lower;
  // Condition metadata is optional.
  const float* records = g_fixture.contents.condition_records;
  g_fixture.contents.condition_records = nullptr;
  GP_CHECK_STATUS(load_fixture(), Status::kOk);
  g_fixture.contents.condition_records = records;
}

void blob_rejects_bad_dimensions() {
  GP_CHECK(prepare());
  const uint32_t tvlg = section_offset(0), safety = section_offset(1), layout = section_offset(2);
  GP_CHECK_STATUS(load_patched(tvlg + 0, 0), Status::kDimensionZero);
  reset_work();
  GP_CHECK_STATUS(load_patched(tvlg + 0, kMaxConditions + 1), Status::kDimensionTooLarge);
  reset_work();
  GP_CHECK_STATUS(load_patched(tvlg + 4, kMaxHorizon + 1), Status::kDimensionTooLarge);
  reset_work();
  GP_CHECK_STATUS(load_patched(tvlg + 8, kMaxStateDim + 1), Status::kDimensionTooLarge);
  reset_work();
  GP_CHECK_STATUS(load_patched(tvlg + 12, kMaxActionDim + 1), Status::kDimensionTooLarge);
  reset_work();
  GP_CHECK_STATUS(load_patched(tvlg + 12, 0), Status::kDimensionZero);
  reset_work();
  GP_CHECK_STATUS(load_patched(tvlg + 4, 19), Status::kSectionLengthMismatch);
  reset_work();
  GP_CHECK_STATUS(load_patched(safety + 0, kMaxJoints + 1), Status::kDimensionTooLarge);
  reset_work();
  GP_CHECK_STATUS(load_patched(safety + 0, 5), Status::kSectionLengthMismatch);
  reset_work();
  GP_CHECK_STATUS(load_patched(safety + 8, 1), Status::kReservedNotZero);
  reset_work();
  GP_CHECK_STATUS(load_patched(layout + 4, kMaxPoints + 1), Status::kDimensionTooLarge);
  reset_work();
  GP_CHECK_STATUS(load_patched(layout + 8, 31), Status::kStateDimMismatch);
  reset_work();
  GP_CHECK_STATUS(load_patched(layout + 0, 0), Status::kDimensionZero);
}

void blob_rejects_bad_values() {
  GP_CHECK(prepare());
  const uint32_t dx = 30, du = 6, step = tvlg_step_floats(dx, du);
  float* block = g_fixture.steps + 37 * step;  // condition 1, t = 17
  const float nan = __builtin_nanf(""), inf = __builtin_inff();
  float saved = block[5];
  block[5] = nan;
  GP_CHECK_STATUS(load_fixture(), Status::kNonFiniteValue);
  block[5] = saved;
  saved = block[du * dx + 2];
  block[du * dx + 2] = -inf;
  GP_CHECK_STATUS(load_fixture(), Status::kNonFiniteValue);
  block[du * dx + 2] = saved;
  float* chol = block + du * dx + du;
  saved = chol[3 * du + 1];
  chol[3 * du + 1] = inf;
  GP_CHECK_STATUS(load_fixture(), Status::kNonFiniteValue);
  chol[3 * du + 1] = saved;
  saved = chol[4 * du + 4];
  chol[4 * du + 4] = 0.0f;
  GP_CHECK_STATUS(load_fixture(), Status::kNonPositiveCholesky);
  chol[4 * du + 4] = -0.01f;
  GP_CHECK_STATUS(load_fixture(), Status::kNonPositiveCholesky);
  chol[4 * du + 4] = saved;
  chol[1 * du + 4] = 1e-3f;
  GP_CHECK_STATUS(load_fixture(), Status::kNonZeroUpperTriangle);
  chol[1 * du + 4] = 0.0f;
  g_fixture.lower[2] = 3.5f;  // above upper = 3
  GP_CHECK_STATUS(load_fixture(), Status::kBadJointLimits);
  g_fixture.lower[2] = nan;
  GP_CHECK_STATUS(load_fixture(), Status::kNonFiniteValue);
  g_fixture.lower[2] = -3.0f;
  g_fixture.max_increment[5] = 0.0f;
  GP_CHECK_STATUS(load_fixture(), Status::kNonPositiveIncrement);
  g_fixture.max_increment[5] = 0.05f;
  g_fixture.point_offsets[4] = nan;
  GP_CHECK_STATUS(load_fixture(), Status::kNonFiniteValue);
  g_fixture.point_offsets[4] = -0.01f;
  saved = g_fixture.records[13];
  g_fixture.records[13] = inf;
  GP_CHECK_STATUS(load_fixture(), Status::kNonFiniteValue);
  g_fixture.records[13] = saved;
  GP_CHECK_STATUS(load_fixture(), Status::kOk);
}

void blob_rejects_inconsistent_sections() {
  GP_CHECK(prepare());
  BlobContents& c = g_fixture.contents;
  c.metadata_horizon = 19;
  GP_CHECK_STATUS(load_fixture(), Status::kHorizonMismatch);
  c.metadata_horizon = 20;
  c.metadata_conditions = 3;
  GP_CHECK_STATUS(load_fixture(), Status::kConditionCountMismatch);
  c.metadata_conditions = 4;
  c.metadata_points = 2;
  GP_CHECK_STATUS(load_fixture(), Status::kPointCountMismatch);
  c.metadata_points = 3;
  c.layout_points = 2;  // layout dX = 24, controller dX = 30
  c.metadata_points = 2;
  GP_CHECK_STATUS(load_fixture(), Status::kStateDimMismatch);
  c.layout_points = 3;
  c.metadata_points = 3;
  c.safety_joints = 5;
  GP_CHECK_STATUS(load_fixture(), Status::kJointCountMismatch);
  c.layout_joints = 5;  // n = 5 everywhere except the controller's dU = 6
  GP_CHECK_STATUS(load_fixture(), Status::kActionDimMismatch);
  c.layout_joints = 6;
  c.safety_joints = 6;
  GP_CHECK_STATUS(load_fixture(), Status::kOk);
}

void blob_error_reports_offending_offset() {
  GP_CHECK(prepare());
  const uint32_t du = 6, dx = 30, step = tvlg_step_floats(dx, du);
  const uint32_t b = 2 * 20 + 3, e = 17;  // condition 2, t = 3, K entry 17
  g_fixture.steps[b * step + e] = __builtin_nanf("");
  const size_t size = encode_fixture(g_fixture, g_work, sizeof g_work);
  GP_CHECK(size != 0);
  BlobView v;
  BlobError error;
  GP_CHECK_STATUS(blob_load(g_work, size, &v, &error), Status::kNonFiniteValue);
  GP_CHECK(error.status == Status::kNonFiniteValue);
  const uint32_t tvlg = read_u32_le(g_work + section_entry_offset(0) + entry_offset::kOffset);
  GP_CHECK(error.offset == tvlg + kSectionHeaderSize + 4 * (b * step + e));
  GP_CHECK(strcmp(error.field, "tvlg.K_t") == 0);
  GP_CHECK(v.bytes == nullptr);  // the view is cleared on failure
  g_fixture.steps[b * step + e] = 0.0f;
}

}  // namespace gpsplace::testing
