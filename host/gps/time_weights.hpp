#pragma once
// Per-step weights of the task cost (paper eqs. 8–9). Index t = 0..T−1 here is the paper's
// step t+1 = 1..T.
#include <optional>
#include <string>

#include <Eigen/Core>

namespace gpsplace::gps {

enum class TimeWeightMode {
  kPaper,     // eq. 8: ω_t = t/(2T) for t ≤ T/2, 3t/(2T) − 1/2 for T/2 < t ≤ T
  kLinear,    // ω_t = t/T
  kConstant,  // ω_t = 1
};

// ω (length T ≥ 1) for the mode, plus `final_weight` (ω̃_T of eq. 9, 10 in the paper) added to
// the last entry, so the last step's total weight is ω_T + ω̃_T. final_weight applies to every
// mode (pass 0 for none). Returns an empty vector for T < 1.
Eigen::VectorXd time_weights(TimeWeightMode mode, int T, double final_weight);

// "paper", "linear" or "constant"; nullopt for anything else (callers report the config key).
std::optional<TimeWeightMode> parse_time_weight_mode(const std::string& name);

}  // namespace gpsplace::gps
