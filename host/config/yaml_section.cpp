#include "config/yaml_section.hpp"

#include <cmath>

namespace gpsplace::host {

YamlSection::YamlSection(const YAML::Node& node, std::string file, std::string path)
    : node_(node), file_(std::move(file)), path_(std::move(path)) {
  if (node_ && !node_.IsNull() && !node_.IsMap()) {
    throw ConfigError(file_ + ": '" + path_ + "' must be a map of keys");
  }
}

void YamlSection::fail(const std::string& key, const std::string& expected) const {
  const std::string where = path_.empty() ? key : path_ + "." + key;
  throw ConfigError(file_ + ": key '" + where + "': expected " + expected);
}

bool YamlSection::has(const std::string& key) const {
  return node_ && node_.IsMap() && node_[key];
}

double YamlSection::number(const std::string& key, double fallback, double min, double max) {
  known_.insert(key);
  if (!has(key)) return fallback;
  double v = 0.0;
  try {
    v = node_[key].as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "a number in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  if (!std::isfinite(v) || v < min || v > max) {
    fail(key, "a number in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                  node_[key].as<std::string>());
  }
  return v;
}

int YamlSection::integer(const std::string& key, int fallback, int min, int max) {
  known_.insert(key);
  if (!has(key)) return fallback;
  long long v = 0;
  try {
    v = node_[key].as<long long>();
  } catch (const YAML::Exception&) {
    fail(key, "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  if (v < min || v > max) {
    fail(key, "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "], got " +
                  std::to_string(v));
  }
  return static_cast<int>(v);
}

uint64_t YamlSection::seed(const std::string& key, uint64_t fallback) {
  known_.insert(key);
  if (!has(key)) return fallback;
  try {
    return node_[key].as<uint64_t>();
  } catch (const YAML::Exception&) {
    fail(key, "a non-negative integer seed");
  }
}

bool YamlSection::boolean(const std::string& key, bool fallback) {
  known_.insert(key);
  if (!has(key)) return fallback;
  try {
    return node_[key].as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "true or false");
  }
}

std::string YamlSection::text(const std::string& key, const std::string& fallback) {
  known_.insert(key);
  if (!has(key)) return fallback;
  if (!node_[key].IsScalar()) fail(key, "a string");
  return node_[key].as<std::string>();
}

YamlSection YamlSection::section(const std::string& key) {
  known_.insert(key);
  const std::string child = path_.empty() ? key : path_ + "." + key;
  return YamlSection(has(key) ? node_[key] : YAML::Node(), file_, child);
}

void YamlSection::reject_unknown_keys() const {
  if (!node_ || !node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (known_.count(key) == 0) {
      std::string list;
      for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
      fail(key, "one of the known keys (" + list + ") — unknown key");
    }
  }
}

}  // namespace gpsplace::host
