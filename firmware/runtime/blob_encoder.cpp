// Blob encoder (blob_encoder.hpp). Sections are written in type order, each at the next
// 16-byte boundary, zero padding in between.
#include "gpsplace/blob_encoder.hpp"

#include <string.h>

#include "gpsplace/blob.hpp"
#include "gpsplace/crc32.hpp"

namespace gpsplace {
namespace {

constexpr uint32_t kMaxEncodedSections = 4;

struct PlannedSection {
  uint32_t type;
  uint32_t header[4];
  const float* arrays[3];
  uint64_t array_floats[3];
  uint64_t length;  // payload bytes
};

uint64_t align_up(uint64_t value) {
  return (value + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment;
}

uint32_t plan(const BlobContents& c, PlannedSection* out) {
  uint32_t n = 0;
  if (c.tvlg_steps != nullptr) {
    PlannedSection& s = out[n++];
    s = PlannedSection{};
    s.type = kSectionTvlgController;
    s.header[0] = c.conditions;
    s.header[1] = c.horizon;
    s.header[2] = c.state_dim;
    s.header[3] = c.action_dim;
    s.arrays[0] = c.tvlg_steps;
    s.array_floats[0] = static_cast<uint64_t>(c.conditions) * c.horizon *
                        (static_cast<uint64_t>(c.action_dim) * c.state_dim + c.action_dim +
                         static_cast<uint64_t>(c.action_dim) * c.action_dim);
  }
  if (c.lower != nullptr) {
    PlannedSection& s = out[n++];
    s = PlannedSection{};
    s.type = kSectionSafetyLimits;
    s.header[0] = c.safety_joints;
    s.arrays[0] = c.lower;
    s.arrays[1] = c.upper;
    s.arrays[2] = c.max_increment;
    s.array_floats[0] = s.array_floats[1] = s.array_floats[2] = c.safety_joints;
  }
  if (c.layout_joints != 0) {
    PlannedSection& s = out[n++];
    s = PlannedSection{};
    s.type = kSectionStateLayout;
    s.header[0] = c.layout_joints;
    s.header[1] = c.layout_points;
    s.header[2] = 2 * c.layout_joints + 6 * c.layout_points;
    s.arrays[0] = c.point_offsets;
    s.array_floats[0] = 3ull * c.layout_points;
  }
  if (c.condition_records != nullptr) {
    PlannedSection& s = out[n++];
    s = PlannedSection{};
    s.type = kSectionConditionMetadata;
    s.header[0] = c.metadata_conditions;
    s.header[1] = c.metadata_points;
    s.header[2] = c.metadata_horizon;
    s.arrays[0] = c.condition_records;
    s.array_floats[0] = static_cast<uint64_t>(c.metadata_conditions) * (3ull * c.metadata_points + 1);
  }
  for (uint32_t i = 0; i < n; ++i) {
    out[i].length = kSectionHeaderSize +
                    4 * (out[i].array_floats[0] + out[i].array_floats[1] + out[i].array_floats[2]);
  }
  return n;
}

// Total blob bytes, or 0 when they do not fit the 32-bit size fields.
uint64_t planned_size(const PlannedSection* sections, uint32_t count) {
  uint64_t end = align_up(section_entry_offset(count));
  for (uint32_t i = 0; i < count; ++i) end = align_up(end) + sections[i].length;
  return end > 0xffffffffull ? 0 : end;
}

}  // namespace

size_t blob_encoded_size(const BlobContents& contents) {
  PlannedSection sections[kMaxEncodedSections];
  const uint32_t count = plan(contents, sections);
  return static_cast<size_t>(planned_size(sections, count));
}

Status blob_encode(const BlobContents& contents, uint8_t* out, size_t capacity, size_t* written) {
  if (out == nullptr || written == nullptr) return Status::kNullArgument;
  *written = 0;
  PlannedSection sections[kMaxEncodedSections];
  const uint32_t count = plan(contents, sections);
  const uint64_t total = planned_size(sections, count);
  if (total == 0) return Status::kDimensionTooLarge;
  if (total > capacity) return Status::kArenaTooSmall;
  for (uint32_t i = 0; i < count; ++i) {
    for (int a = 0; a < 3; ++a) {
      if (sections[i].array_floats[a] != 0 && sections[i].arrays[a] == nullptr) {
        return Status::kNullArgument;
      }
    }
  }
  memset(out, 0, static_cast<size_t>(total));
  write_u32_le(out + header_offset::kMagic, kBlobMagic);
  write_u16_le(out + header_offset::kVersion, kBlobFormatVersion);
  write_u16_le(out + header_offset::kHeaderSize, kBlobHeaderSize);
  write_u32_le(out + header_offset::kTotalSize, static_cast<uint32_t>(total));
  write_u32_le(out + header_offset::kFlags, contents.flags);
  write_u32_le(out + header_offset::kSectionCount, count);
  uint64_t cursor = align_up(section_entry_offset(count));
  for (uint32_t i = 0; i < count; ++i) {
    const PlannedSection& s = sections[i];
    cursor = align_up(cursor);
    uint8_t* entry = out + section_entry_offset(i);
    write_u32_le(entry + entry_offset::kType, s.type);
    write_u32_le(entry + entry_offset::kOffset, static_cast<uint32_t>(cursor));
    write_u32_le(entry + entry_offset::kLength, static_cast<uint32_t>(s.length));
    uint8_t* p = out + cursor;
    for (int w = 0; w < 4; ++w) write_u32_le(p + 4 * w, s.header[w]);
    p += kSectionHeaderSize;
    for (int a = 0; a < 3; ++a) {
      const size_t bytes = static_cast<size_t>(4 * s.array_floats[a]);
      if (bytes != 0) memcpy(p, s.arrays[a], bytes);  // floats are stored in host byte order = LE
      p += bytes;
    }
    cursor += s.length;
  }
  blob_reseal(out, static_cast<size_t>(total));
  *written = static_cast<size_t>(total);
  return Status::kOk;
}

void blob_reseal(uint8_t* bytes, size_t size) {
  if (bytes == nullptr || size < kBlobHeaderSize) return;
  size_t total = read_u32_le(bytes + header_offset::kTotalSize);
  if (total > size) total = size;
  if (total < kBlobCrcStart) return;
  write_u32_le(bytes + header_offset::kCrc, crc32_update(0, bytes + kBlobCrcStart, total - kBlobCrcStart));
}

}  // namespace gpsplace
