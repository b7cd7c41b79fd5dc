#include "train/cnn_blob.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

#include "blob/blob_writer.hpp"
#include "gpsplace/blob.hpp"
#include "gpsplace/blob_encoder.hpp"
#include "gpsplace/blob_view.hpp"

namespace gpsplace::host {

namespace {

uint32_t align_up(uint32_t v) { return (v + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment; }

// Loads bytes (copied into 4-byte aligned memory) and throws naming the failure.
void check_loads(const std::vector<uint8_t>& bytes, const char* what) {
  ValidatedBlob loaded;
  load_blob_bytes(bytes, &loaded);
  if (loaded.status != Status::kOk) {
    throw std::invalid_argument(std::string(what) + ": " + describe_blob_error(loaded.error));
  }
}

}  // namespace

std::vector<uint8_t> append_blob_sections(const std::vector<uint8_t>& base,
                                          const std::vector<std::pair<uint32_t, std::vector<uint8_t>>>& extra) {
  check_loads(base, "the base blob is invalid");
  const uint32_t old_count = read_u32_le(base.data() + header_offset::kSectionCount);
  const uint32_t count = old_count + static_cast<uint32_t>(extra.size());
  if (count > kMaxSections) throw std::invalid_argument("too many sections for one blob");

  struct Piece {
    uint32_t type;
    const uint8_t* data;
    uint32_t length;
  };
  std::vector<Piece> pieces;
  for (uint32_t i = 0; i < old_count; ++i) {
    const uint8_t* e = base.data() + section_entry_offset(i);
    pieces.push_back({read_u32_le(e + entry_offset::kType), base.data() + read_u32_le(e + entry_offset::kOffset),
                      read_u32_le(e + entry_offset::kLength)});
  }
  for (const auto& [type, payload] : extra) {
    for (const Piece& p : pieces) {
      if (p.type == type) throw std::invalid_argument("section type " + std::to_string(type) + " is already present");
    }
    pieces.push_back({type, payload.data(), static_cast<uint32_t>(payload.size())});
  }

  uint32_t offset = align_up(section_entry_offset(count));
  std::vector<uint32_t> offsets;
  for (const Piece& p : pieces) {
    offsets.push_back(offset);
    offset = align_up(offset + p.length);
  }
  std::vector<uint8_t> out(offset, 0);
  std::memcpy(out.data(), base.data(), kBlobHeaderSize);
  write_u32_le(out.data() + header_offset::kTotalSize, offset);
  write_u32_le(out.data() + header_offset::kSectionCount, count);
  for (uint32_t i = 0; i < count; ++i) {
    uint8_t* e = out.data() + section_entry_offset(i);
    write_u32_le(e + entry_offset::kType, pieces[i].type);
    write_u32_le(e + entry_offset::kOffset, offsets[i]);
    write_u32_le(e + entry_offset::kLength, pieces[i].length);
    write_u32_le(e + entry_offset::kReserved, 0);
    if (pieces[i].length > 0) std::memcpy(out.data() + offsets[i], pieces[i].data, pieces[i].length);
  }
  blob_reseal(out.data(), out.size());
  check_loads(out, "the blob with the added sections is invalid");
  return out;
}

std::vector<uint8_t> cnn_policy_blob(const std::vector<uint8_t>& controller_blob,
                                     const std::vector<uint8_t>& cnn_section,
                                     const std::vector<uint8_t>& normalisation_section) {
  return append_blob_sections(controller_blob, {{kSectionCnnPolicy, cnn_section},
                                                {kSectionObservationNormalisation, normalisation_section}});
}

}  // namespace gpsplace::host
