// Host blob writer and reader (blob_writer.hpp).
#include "blob_writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "gpsplace/blob.hpp"
#include "gpsplace/blob_encoder.hpp"

namespace gpsplace::host {
namespace {

void require_size(const char* field, size_t actual, size_t expected) {
  if (actual != expected) {
    throw std::invalid_argument(std::string("blob spec: ") + field + " has " + std::to_string(actual) +
                                " values, expected " + std::to_string(expected));
  }
}

std::vector<float> to_float(const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); }

template <typename T>
void copy_step(TvlgSpec* s, uint32_t c, uint32_t t, const T* gain, const T* offset, const T* chol) {
  if (c >= s->conditions || t >= s->horizon) throw std::invalid_argument("blob spec: step index out of range");
  const size_t b = static_cast<size_t>(c) * s->horizon + t;
  const size_t kx = static_cast<size_t>(s->action_dim) * s->state_dim, uu = static_cast<size_t>(s->action_dim) * s->action_dim;
  for (size_t e = 0; e < kx; ++e) s->K[b * kx + e] = gain[e];
  for (size_t e = 0; e < s->action_dim; ++e) s->k[b * s->action_dim + e] = offset[e];
  for (size_t e = 0; e < uu; ++e) s->L[b * uu + e] = chol[e];
}

std::string errno_text() { return std::strerror(errno); }

}  // namespace

void TvlgSpec::resize(uint32_t m, uint32_t t, uint32_t dx, uint32_t du) {
  conditions = m;
  horizon = t;
  state_dim = dx;
  action_dim = du;
  const size_t blocks = static_cast<size_t>(m) * t;
  K.assign(blocks * du * dx, 0.0);
  k.assign(blocks * du, 0.0);
  L.assign(blocks * du * du, 0.0);
}

void TvlgSpec::set_step(uint32_t c, uint32_t t, const double* gain, const double* offset, const double* chol) {
  copy_step(this, c, t, gain, offset, chol);
}
void TvlgSpec::set_step(uint32_t c, uint32_t t, const float* gain, const float* offset, const float* chol) {
  copy_step(this, c, t, gain, offset, chol);
}

std::string describe_blob_error(const BlobError& error) {
  return std::string(status_name(error.status)) + " at byte " + std::to_string(error.offset) + " (" +
         (error.field != nullptr ? error.field : "") + ")";
}

std::vector<uint8_t> write_blob(const BlobSpec& spec) {
  const TvlgSpec& tv = spec.tvlg;
  const uint32_t dx = tv.state_dim, du = tv.action_dim;
  const size_t blocks = static_cast<size_t>(tv.conditions) * tv.horizon;
  require_size("tvlg.K", tv.K.size(), blocks * du * dx);
  require_size("tvlg.k", tv.k.size(), blocks * du);
  require_size("tvlg.L", tv.L.size(), blocks * du * du);
  const size_t n = spec.safety.lower.size();
  require_size("safety.upper", spec.safety.upper.size(), n);
  require_size("safety.max_increment", spec.safety.max_increment.size(), n);
  if (spec.layout.point_offsets.size() % 3 != 0) {
    throw std::invalid_argument("blob spec: layout.point_offsets size is not a multiple of 3");
  }
  const uint32_t points = static_cast<uint32_t>(spec.layout.point_offsets.size() / 3);
  for (size_t c = 0; c < spec.conditions.size(); ++c) {
    require_size(("conditions[" + std::to_string(c) + "].target_points").c_str(),
                 spec.conditions[c].target_points.size(), 3 * static_cast<size_t>(points));
  }
  // Stored step block: K column-major, k, L row-major (blob.hpp).
  const size_t step = tvlg_step_floats(dx, du);
  std::vector<float> steps(blocks * step);
  for (size_t b = 0; b < blocks; ++b) {
    float* out = steps.data() + b * step;
    for (uint32_t i = 0; i < du; ++i) {
      for (uint32_t j = 0; j < dx; ++j) out[j * du + i] = static_cast<float>(tv.K[b * du * dx + i * dx + j]);
    }
    for (uint32_t i = 0; i < du; ++i) out[du * dx + i] = static_cast<float>(tv.k[b * du + i]);
    for (uint32_t e = 0; e < du * du; ++e) out[du * dx + du + e] = static_cast<float>(tv.L[b * du * du + e]);
  }
  const std::vector<float> lower = to_float(spec.safety.lower), upper = to_float(spec.safety.upper);
  const std::vector<float> inc = to_float(spec.safety.max_increment);
  const std::vector<float> offsets = to_float(spec.layout.point_offsets);
  std::vector<float> records;
  for (const ConditionSpec& c : spec.conditions) {
    for (double v : c.target_points) records.push_back(static_cast<float>(v));
    records.push_back(static_cast<float>(c.target_attitude_z));
  }
  BlobContents contents{};
  contents.conditions = tv.conditions;
  contents.horizon = tv.horizon;
  contents.state_dim = dx;
  contents.action_dim = du;
  contents.tvlg_steps = steps.data();
  contents.safety_joints = static_cast<uint32_t>(n);
  contents.lower = lower.data();
  contents.upper = upper.data();
  contents.max_increment = inc.data();
  contents.layout_joints = spec.layout.joints;
  contents.layout_points = points;
  contents.point_offsets = offsets.data();
  if (!spec.conditions.empty()) {
    contents.metadata_conditions = static_cast<uint32_t>(spec.conditions.size());
    contents.metadata_points = points;
    contents.metadata_horizon = tv.horizon;
    contents.condition_records = records.data();
  }
  std::vector<uint8_t> bytes(blob_encoded_size(contents));
  size_t written = 0;
  const Status st = blob_encode(contents, bytes.data(), bytes.size(), &written);
  if (st != Status::kOk) throw std::invalid_argument(std::string("blob spec: encoding failed: ") + status_name(st));
  bytes.resize(written);
  BlobView view;
  BlobError error;
  if (blob_load(bytes.data(), bytes.size(), &view, &error) != Status::kOk) {
    throw std::invalid_argument("blob spec rejected by the loader: " + describe_blob_error(error));
  }
  return bytes;
}

void write_blob_file_atomic(const std::string& path, const std::vector<uint8_t>& bytes) {
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  std::string tmpl = path + ".tmp.XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  if (fd < 0) throw std::runtime_error("cannot create a temporary file next to " + path + ": " + errno_text());
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const std::string why = errno_text();
      ::close(fd);
      ::unlink(name.data());
      throw std::runtime_error("cannot write " + std::string(name.data()) + ": " + why);
    }
    done += static_cast<size_t>(w);
  }
  if (::fchmod(fd, 0644) != 0 || ::fsync(fd) != 0) {
    const std::string why = errno_text();
    ::close(fd);
    ::unlink(name.data());
    throw std::runtime_error("cannot sync " + std::string(name.data()) + ": " + why);
  }
  ::close(fd);
  if (::rename(name.data(), path.c_str()) != 0) {
    const std::string why = errno_text();
    ::unlink(name.data());
    throw std::runtime_error("cannot rename " + std::string(name.data()) + " to " + path + ": " + why);
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);  // persists the rename; failure here leaves a complete file, so it is not fatal
    ::close(dfd);
  }
}

void load_blob_bytes(const std::vector<uint8_t>& bytes, ValidatedBlob* out) {
  out->bytes = bytes;
  out->error = BlobError{Status::kOk, 0, ""};
  // An empty file has no buffer: validate an empty, aligned one so that it reports kTruncated.
  alignas(16) static const uint8_t kEmpty[16] = {};
  const uint8_t* data = out->bytes.empty() ? kEmpty : out->bytes.data();
  out->status = blob_load(data, out->bytes.size(), &out->view, &out->error);
}

bool read_blob_file(const std::string& path, ValidatedBlob* out, std::string* message) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *message = "cannot open " + path + ": " + errno_text();
    return false;
  }
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    *message = "cannot read " + path;
    return false;
  }
  load_blob_bytes(bytes, out);
  return true;
}

}  // namespace gpsplace::host
