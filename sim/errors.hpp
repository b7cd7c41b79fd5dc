#pragma once
// Errors of the simulation's inputs. Both carry a message that names the file and the element
// (URDF link/joint) or key (YAML) at fault; the CLI turns them into exit code 2.
#include <stdexcept>
#include <string>

namespace gpsplace::sim {

// A robot description that cannot be simulated: missing/malformed URDF, unknown link,
// unsupported joint type, branching chain, unsupported geometry.
class ModelError : public std::runtime_error {
 public:
  explicit ModelError(const std::string& what) : std::runtime_error(what) {}
};

// A scene/task configuration that is malformed: unknown key, wrong type, out-of-range value.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace gpsplace::sim
