#pragma once
// One mapping from the exceptions host code throws to the CLI's exit codes, so every
// subcommand treats bad input alike: a bad URDF, scene config or training config is exit 2
// with its message; anything else is `other_exit_code` (1: the operation failed; 2 where the
// command treats every failure as bad input).
#include <cstdio>
#include <exception>

#include "config/yaml_section.hpp"
#include "sim/errors.hpp"

namespace gpsplace::cli {

template <typename Body>
int run_reporting_errors(const char* command, int other_exit_code, Body&& body) {
  try {
    return body();
  } catch (const sim::ModelError& e) {
    std::fprintf(stderr, "gpsplace %s: %s\n", command, e.what());
    return 2;
  } catch (const sim::ConfigError& e) {
    std::fprintf(stderr, "gpsplace %s: %s\n", command, e.what());
    return 2;
  } catch (const host::ConfigError& e) {
    std::fprintf(stderr, "gpsplace %s: %s\n", command, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpsplace %s: %s\n", command, e.what());
    return other_exit_code;
  }
}

}  // namespace gpsplace::cli
