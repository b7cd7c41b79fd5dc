// Fault plan parsing and injection (fault_plan.hpp).
#include "hil/fault_plan.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "gpsplace/link.hpp"

namespace gpsplace::hil {
namespace {

double parse_probability(const std::string& key, const std::string& value) {
  size_t used = 0;
  double p = 0.0;
  try {
    p = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || !std::isfinite(p) || p < 0.0 || p > 1.0) {
    throw std::invalid_argument("--faults: " + key + "=" + value + " is not a probability in [0, 1]");
  }
  return p;
}

uint64_t parse_unsigned(const std::string& key, const std::string& value, uint64_t max) {
  size_t used = 0;
  unsigned long long v = 0;
  try {
    v = std::stoull(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (value.empty() || value[0] == '-' || used != value.size() || v > max) {
    throw std::invalid_argument("--faults: " + key + "=" + value + " is not an integer in [0, " +
                                std::to_string(max) + "]");
  }
  return v;
}

}  // namespace

FaultPlan parse_fault_plan(const std::string& spec) {
  FaultPlan plan;
  bool delay_p_given = false;
  std::stringstream items(spec);
  std::string item;
  while (std::getline(items, item, ',')) {
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) {
      throw std::invalid_argument("--faults: '" + item + "' is not key=value (keys: drop, corrupt, delay_ms, delay_p, nan_at, seed)");
    }
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "drop") {
      plan.drop_probability = parse_probability(key, value);
    } else if (key == "corrupt") {
      plan.corrupt_probability = parse_probability(key, value);
    } else if (key == "delay_ms") {
      plan.delay_ms = static_cast<uint32_t>(parse_unsigned(key, value, 60000));
    } else if (key == "delay_p") {
      plan.delay_probability = parse_probability(key, value);
      delay_p_given = true;
    } else if (key == "nan_at") {
      plan.nan_at_step = static_cast<int>(parse_unsigned(key, value, 1000000));
    } else if (key == "seed") {
      plan.seed = parse_unsigned(key, value, UINT64_MAX);
    } else {
      throw std::invalid_argument("--faults: unknown key '" + key + "' (keys: drop, corrupt, delay_ms, delay_p, nan_at, seed)");
    }
  }
  if (!delay_p_given) plan.delay_probability = 1.0;
  return plan;
}

FaultInjector::FaultInjector(const FaultPlan& plan) : plan_(plan) { rng_seed(&rng_, plan.seed); }

bool FaultInjector::chance(double p) {
  if (p <= 0.0) return false;
  // 32 random bits → [0, 1). A fault kind that is off (p = 0) draws nothing.
  return static_cast<double>(rng_next_u32(&rng_)) * (1.0 / 4294967296.0) < p;
}

FaultAction FaultInjector::apply(std::vector<uint8_t>* frame, uint32_t* delay_ms) {
  *delay_ms = 0;
  if (chance(plan_.drop_probability)) {
    counts_.dropped += 1;
    return FaultAction::kDrop;
  }
  if (frame->size() > kLinkHeaderSize && chance(plan_.corrupt_probability)) {
    const size_t span = frame->size() - kLinkHeaderSize;
    const size_t at = kLinkHeaderSize + rng_next_u32(&rng_) % span;
    const uint8_t flip = static_cast<uint8_t>(1u + rng_next_u32(&rng_) % 255u);  // never 0: a real change
    (*frame)[at] ^= flip;
    counts_.corrupted += 1;
  }
  if (plan_.delay_ms > 0 && chance(plan_.delay_probability)) {
    *delay_ms = plan_.delay_ms;
    counts_.delayed += 1;
  }
  return FaultAction::kSend;
}

}  // namespace gpsplace::hil
