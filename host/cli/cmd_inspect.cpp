// `gpsplace inspect BLOB [--json]`: prints a blob's header, section table, dimensions and the
// runtime loader's verdict. Exit 0 valid, 1 invalid (status name, byte offset and field on
// stderr), 2 bad usage or unreadable file.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "blob_writer.hpp"
#include "cnn/cnn_describe.hpp"
#include "gpsplace/blob.hpp"

namespace gpsplace::cli {
namespace {

const char* section_type_name(uint32_t type) {
  switch (type) {
    case kSectionTvlgController: return "tvlg_controller";
    case kSectionSafetyLimits: return "safety_limits";
    case kSectionStateLayout: return "state_layout";
    case kSectionConditionMetadata: return "condition_metadata";
    case kSectionCnnPolicy: return "cnn_policy";
    case kSectionObservationNormalisation: return "observation_normalisation";
    default: return "unknown";
  }
}

// Raw header and table as stored, readable even when validation fails.
nlohmann::json raw_layout(const std::vector<uint8_t>& b) {
  nlohmann::json j;
  j["file_bytes"] = b.size();
  if (b.size() < kBlobHeaderSize) return j;
  char magic[5] = {static_cast<char>(b[0]), static_cast<char>(b[1]), static_cast<char>(b[2]), static_cast<char>(b[3]), 0};
  for (int i = 0; i < 4; ++i) {
    if (magic[i] < 32 || magic[i] > 126) magic[i] = '?';
  }
  j["magic"] = magic;
  char crc[16];
  std::snprintf(crc, sizeof crc, "0x%08x", read_u32_le(b.data() + header_offset::kCrc));
  j["crc32"] = crc;
  j["format_version"] = read_u16_le(b.data() + header_offset::kVersion);
  j["header_size"] = read_u16_le(b.data() + header_offset::kHeaderSize);
  j["total_size"] = read_u32_le(b.data() + header_offset::kTotalSize);
  j["flags"] = read_u32_le(b.data() + header_offset::kFlags);
  const uint32_t count = read_u32_le(b.data() + header_offset::kSectionCount);
  j["section_count"] = count;
  nlohmann::json sections = nlohmann::json::array();
  for (uint32_t i = 0; i < count && i < kMaxSections && section_entry_offset(i + 1) <= b.size(); ++i) {
    const uint8_t* e = b.data() + section_entry_offset(i);
    const uint32_t type = read_u32_le(e + entry_offset::kType);
    sections.push_back({{"type", type}, {"name", section_type_name(type)},
                        {"offset", read_u32_le(e + entry_offset::kOffset)},
                        {"length", read_u32_le(e + entry_offset::kLength)}});
  }
  j["sections"] = sections;
  return j;
}

nlohmann::json dimensions(const BlobView& v) {
  nlohmann::json j;
  j["tvlg"] = {{"conditions", v.tvlg.conditions}, {"horizon", v.tvlg.horizon},
               {"state_dim", v.tvlg.state_dim}, {"action_dim", v.tvlg.action_dim}};
  nlohmann::json lower = nlohmann::json::array(), upper = nlohmann::json::array(), inc = nlohmann::json::array();
  for (uint32_t i = 0; i < v.safety.joints; ++i) {
    lower.push_back(v.safety.lower[i]);
    upper.push_back(v.safety.upper[i]);
    inc.push_back(v.safety.max_increment[i]);
  }
  j["safety"] = {{"joints", v.safety.joints}, {"lower_rad", lower}, {"upper_rad", upper}, {"max_increment_rad", inc}};
  nlohmann::json offsets = nlohmann::json::array();
  for (uint32_t p = 0; p < v.layout.points; ++p) {
    offsets.push_back({v.layout.point_offsets[3 * p], v.layout.point_offsets[3 * p + 1], v.layout.point_offsets[3 * p + 2]});
  }
  j["state_layout"] = {{"joints", v.layout.joints}, {"points", v.layout.points},
                       {"state_dim", v.layout.state_dim}, {"point_offsets_m", offsets}};
  if (v.has_cnn) {
    // The CNN and its normalisation, described by the CNN host library (layers, sizes, int8
    // quantisation tensors).
    for (uint32_t i = 0; i < v.section_count; ++i) {
      if (v.sections[i].type == kSectionCnnPolicy) {
        j["cnn_policy"] = nlohmann::json::parse(
            cnn::describe_cnn_section(v.bytes + v.sections[i].offset, v.sections[i].length));
      }
    }
    const ObservationNormalisationView& n = v.cnn.normalisation;
    j["observation_normalisation"] = {
        {"joint_dim", n.joint_dim},
        {"phase_input", n.phase_input != 0},
        {"image_channels", n.image_channels},
        {"joint_mean", std::vector<float>(n.joint_mean, n.joint_mean + n.joint_dim)},
        {"joint_std", std::vector<float>(n.joint_std, n.joint_std + n.joint_dim)},
        {"image_mean", std::vector<float>(n.image_mean, n.image_mean + n.image_channels)},
        {"image_std", std::vector<float>(n.image_std, n.image_std + n.image_channels)}};
  }
  if (v.metadata.conditions != 0) {
    nlohmann::json conds = nlohmann::json::array();
    const uint32_t record = 3 * v.metadata.points + 1;
    for (uint32_t c = 0; c < v.metadata.conditions; ++c) {
      const float* r = v.metadata.records + c * record;
      nlohmann::json pts = nlohmann::json::array();
      for (uint32_t e = 0; e + 1 < record; ++e) pts.push_back(r[e]);
      conds.push_back({{"target_points_m", pts}, {"target_attitude_z_rad", r[record - 1]}});
    }
    j["conditions"] = conds;
  }
  return j;
}

void print_text(const nlohmann::json& raw, const host::ValidatedBlob& blob) {
  std::printf("file bytes      %zu\n", raw["file_bytes"].get<size_t>());
  if (raw.contains("magic")) {
    std::printf("magic           %s\n", raw["magic"].get<std::string>().c_str());
    std::printf("format version  %u\n", raw["format_version"].get<unsigned>());
    std::printf("header size     %u\n", raw["header_size"].get<unsigned>());
    std::printf("total size      %u\n", raw["total_size"].get<unsigned>());
    std::printf("crc32           %s\n", raw["crc32"].get<std::string>().c_str());
    std::printf("flags           0x%x\n", raw["flags"].get<unsigned>());
    std::printf("sections        %u\n", raw["section_count"].get<unsigned>());
    for (const auto& s : raw["sections"]) {
      std::printf("  type %-3u %-26s offset %-8u length %u\n", s["type"].get<unsigned>(),
                  s["name"].get<std::string>().c_str(), s["offset"].get<unsigned>(), s["length"].get<unsigned>());
    }
  }
  if (blob.status == Status::kOk) {
    const BlobView& v = blob.view;
    std::printf("tvlg            M=%u T=%u dX=%u dU=%u\n", v.tvlg.conditions, v.tvlg.horizon, v.tvlg.state_dim, v.tvlg.action_dim);
    std::printf("safety          n=%u\n", v.safety.joints);
    for (uint32_t i = 0; i < v.safety.joints; ++i) {
      std::printf("  joint %u  [%.4f, %.4f] rad, max increment %.4f rad\n", i, v.safety.lower[i], v.safety.upper[i],
                  v.safety.max_increment[i]);
    }
    std::printf("state layout    n=%u P=%u dX=%u\n", v.layout.joints, v.layout.points, v.layout.state_dim);
    std::printf("conditions      %u with metadata\n", v.metadata.conditions);
    if (v.has_cnn) {
      const CnnDims& d = v.cnn.dims;
      std::printf("cnn policy      %s, image %ux%ux%u, conv %u/%u%s%s, fc1 %u, joints %u%s, fc2 %u, actions %u\n",
                  cnn_numeric_format_name(v.cnn.format), d.image_height, d.image_width,
                  d.image_channels, d.conv1_channels, d.conv2_channels, d.pool_after_conv2 ? " +pool2" : "",
                  cnn_soft_argmax(d) ? " +soft-argmax" : "", d.fc1_outputs, d.joint_dim,
                  v.cnn.normalisation.phase_input ? " (last: phase)" : "", d.fc2_outputs, d.action_dim);
    }
    std::printf("validation      ok\n");
  } else {
    std::printf("validation      %s\n", host::describe_blob_error(blob.error).c_str());
  }
}

}  // namespace

int run_inspect(int argc, char** argv) {
  CLI::App app{"Print a parameter blob's header, sections and dimensions, and validate it", "gpsplace inspect"};
  std::string path;
  bool json = false;
  app.add_option("blob", path, "blob file")->required();
  app.add_flag("--json", json, "print JSON instead of text");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  host::ValidatedBlob blob;
  std::string message;
  if (!host::read_blob_file(path, &blob, &message)) {
    std::fprintf(stderr, "gpsplace inspect: %s\n", message.c_str());
    return 2;
  }
  const nlohmann::json raw = raw_layout(blob.bytes);
  if (json) {
    nlohmann::json out = {{"file", path}, {"header", raw}, {"valid", blob.status == Status::kOk}};
    if (blob.status == Status::kOk) {
      out["dimensions"] = dimensions(blob.view);
    } else {
      out["error"] = {{"status", status_name(blob.error.status)}, {"offset", blob.error.offset},
                      {"field", blob.error.field != nullptr ? blob.error.field : ""}};
    }
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    print_text(raw, blob);
  }
  if (blob.status != Status::kOk) {
    std::fprintf(stderr, "gpsplace inspect: %s: invalid blob: %s\n", path.c_str(), host::describe_blob_error(blob.error).c_str());
    return 1;
  }
  return 0;
}

}  // namespace gpsplace::cli
