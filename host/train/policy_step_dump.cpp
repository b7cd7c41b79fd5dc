#include "train/policy_step_dump.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "io/npy.hpp"
#include "io/npy_read.hpp"

namespace gpsplace::host {

namespace {

std::string step_directory(const std::string& dir, int iteration) {
  char sub[64];
  std::snprintf(sub, sizeof sub, "/itr_%03d/policy_step", iteration);
  return dir + sub;
}

// Floats and integers alike as float64 (the dump's one numeric dtype besides the images).
template <typename T>
void write_as_float64(const std::string& path, const std::vector<T>& v, const std::vector<size_t>& shape) {
  const std::vector<double> d(v.begin(), v.end());
  std::string error;
  if (!io::write_npy(path, d.data(), shape, &error)) throw std::runtime_error(error);
}

}  // namespace

void write_policy_step_dump(const std::string& dir, const PolicyStepRecord& record) {
  if (record.set == nullptr) throw std::runtime_error("internal: a policy-step record without its set");
  const cnn::PolicyTrainingSet& s = *record.set;
  const std::string out = step_directory(dir, record.iteration);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw std::runtime_error(out + ": cannot create dump directory: " + ec.message());
  const size_t n = s.count;
  if (n == 0 || record.condition.size() != n || record.sample.size() != n || record.time_step.size() != n ||
      record.round.size() != n || record.perturbed.size() != n || s.target_action.size() % n != 0 || s.joint_info.size() % n != 0) {
    throw std::runtime_error("internal: the policy-step record disagrees with its set");
  }
  const size_t dU = s.target_action.size() / n;
  const size_t J = s.joint_info.size() / n;
  if (s.precision.size() != n * dU * dU) {
    throw std::runtime_error("internal: the policy-step set's arrays disagree");
  }
  if (record.image_shape.size() != 3 ||
      record.image_shape[0] * record.image_shape[1] * record.image_shape[2] * n != s.images.size()) {
    throw std::runtime_error("internal: the policy-step record's image shape disagrees with its images");
  }
  const std::vector<size_t> image_shape = {n, record.image_shape[0], record.image_shape[1], record.image_shape[2]};
  std::string error;
  if (!io::write_npy_u8(out + "/images.npy", s.images.data(), image_shape, &error)) throw std::runtime_error(error);
  write_as_float64(out + "/joint_info.npy", s.joint_info, {n, J});
  write_as_float64(out + "/target_action.npy", s.target_action, {n, dU});
  write_as_float64(out + "/precision.npy", s.precision, {n, dU, dU});
  write_as_float64(out + "/condition.npy", record.condition, {n});
  write_as_float64(out + "/sample.npy", record.sample, {n});
  write_as_float64(out + "/time_step.npy", record.time_step, {n});
  write_as_float64(out + "/round.npy", record.round, {n});
  write_as_float64(out + "/perturbed.npy", record.perturbed, {n});
}

bool read_policy_step_dump(const std::string& step_dir, PolicyStepDump* out, std::string* error) {
  auto fail = [&](const std::string& message) {
    if (error != nullptr) *error = message;
    if (out != nullptr) *out = PolicyStepDump{};
    return false;
  };
  if (out == nullptr) return fail("no dump to read into");
  *out = PolicyStepDump{};
  PolicyStepDump d;
  io::NpyArray a;
  std::string e;
  auto load = [&](const char* name, bool bytes, size_t dims) {
    if (!io::read_npy(step_dir + "/" + name, &a, &e)) return false;
    if (a.is_bytes != bytes || a.shape.size() != dims) {
      e = step_dir + "/" + name + ": expected a " + std::to_string(dims) + "-d " + (bytes ? "uint8" : "float64") +
          " array";
      return false;
    }
    return true;
  };
  if (!load("images.npy", true, 4)) return fail(e);
  const size_t n = a.shape[0];
  d.image_height = static_cast<int>(a.shape[1]);
  d.image_width = static_cast<int>(a.shape[2]);
  d.image_channels = static_cast<int>(a.shape[3]);
  d.set.count = n;
  d.set.images = std::move(a.bytes);
  auto floats = [&](const char* name, size_t dims, std::vector<float>* v) {
    if (!load(name, false, dims)) return false;
    if (a.shape[0] != n) {
      e = step_dir + "/" + name + ": " + std::to_string(a.shape[0]) + " rows, images.npy has " + std::to_string(n);
      return false;
    }
    v->assign(a.values.begin(), a.values.end());
    return true;
  };
  if (!floats("joint_info.npy", 2, &d.set.joint_info)) return fail(e);
  if (!floats("target_action.npy", 2, &d.set.target_action)) return fail(e);
  const size_t dU = a.shape[1];
  if (!floats("precision.npy", 3, &d.set.precision)) return fail(e);
  if (a.shape[1] != dU || a.shape[2] != dU) {
    return fail(step_dir + "/precision.npy: not count x dU x dU with dU = " + std::to_string(dU) +
                " from target_action.npy");
  }
  auto ints = [&](const char* name, std::vector<int>* v) {
    std::vector<float> f;
    if (!floats(name, 1, &f)) return false;
    v->assign(f.begin(), f.end());
    return true;
  };
  if (!ints("condition.npy", &d.condition) || !ints("sample.npy", &d.sample) || !ints("time_step.npy", &d.time_step) ||
      !ints("round.npy", &d.round) || !ints("perturbed.npy", &d.perturbed)) {
    return fail(e);
  }
  *out = std::move(d);
  return true;
}

}  // namespace gpsplace::host
