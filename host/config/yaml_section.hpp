#pragma once
// Reading one YAML map of a config file with exact error messages: every key is checked
// against the keys the reader asked for (an unknown key is an error, so a typo never silently
// falls back to a default), and every error names the file, the key path and what was expected.
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

namespace gpsplace::host {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class YamlSection {
 public:
  // `node` may be null/undefined (an absent section: every read returns its default).
  YamlSection(const YAML::Node& node, std::string file, std::string path);

  double number(const std::string& key, double fallback, double min, double max);
  int integer(const std::string& key, int fallback, int min, int max);
  uint64_t seed(const std::string& key, uint64_t fallback);
  bool boolean(const std::string& key, bool fallback);
  std::string text(const std::string& key, const std::string& fallback);
  // A child map, for nested sections.
  YamlSection section(const std::string& key);
  bool has(const std::string& key) const;

  // Throws ConfigError for any key of the map that no read above asked for.
  void reject_unknown_keys() const;

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;

 private:
  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> known_;
};

}  // namespace gpsplace::host
