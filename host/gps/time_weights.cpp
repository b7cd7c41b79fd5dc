#include "time_weights.hpp"

namespace gpsplace::gps {

Eigen::VectorXd time_weights(TimeWeightMode mode, int T, double final_weight) {
  if (T < 1) return Eigen::VectorXd();
  Eigen::VectorXd w(T);
  const double TT = static_cast<double>(T);
  for (int i = 0; i < T; ++i) {
    const double t = static_cast<double>(i + 1);  // paper's 1-based step
    switch (mode) {
      case TimeWeightMode::kPaper:
        // 2t ≤ T is the exact integer test of t ≤ T/2, also for odd T.
        w(i) = (2 * (i + 1) <= T) ? t / (2.0 * TT) : 3.0 * t / (2.0 * TT) - 0.5;
        break;
      case TimeWeightMode::kLinear: w(i) = t / TT; break;
      case TimeWeightMode::kConstant: w(i) = 1.0; break;
    }
  }
  w(T - 1) += final_weight;
  return w;
}

std::optional<TimeWeightMode> parse_time_weight_mode(const std::string& name) {
  if (name == "paper") return TimeWeightMode::kPaper;
  if (name == "linear") return TimeWeightMode::kLinear;
  if (name == "constant") return TimeWeightMode::kConstant;
  return std::nullopt;
}

}  // namespace gpsplace::gps
