#pragma once
// Faults the HIL harness injects into the sensor frames it sends (host → controller), parsed
// from `--faults drop=P,corrupt=P,delay_ms=D,delay_p=P,nan_at=T,seed=S` (any subset):
//   drop=P      each transmission of a sensor frame is withheld with probability P
//   corrupt=P   each transmission has one byte of its payload or CRC replaced by a different
//               value with probability P (the header stays intact, so the controller's decoder
//               keeps framing and must reject the frame by its CRC)
//   delay_ms=D  a transmission waits D ms before it is sent ...
//   delay_p=P   ... with probability P (default 1 when delay_ms is given)
//   nan_at=T    the sensor frame of control step T carries a NaN joint angle (q_1)
//   seed=S      seed of the injector's own generator (default 1), independent of the episode's
// Every resend of a frame passes through the injector again.
#include <cstdint>
#include <string>
#include <vector>

#include "gpsplace/rng.hpp"

namespace gpsplace::hil {

struct FaultPlan {
  double drop_probability = 0.0;
  double corrupt_probability = 0.0;
  uint32_t delay_ms = 0;
  double delay_probability = 1.0;
  int nan_at_step = -1;  // -1: none
  uint64_t seed = 1;
};

// Throws std::invalid_argument naming the offending key or value.
FaultPlan parse_fault_plan(const std::string& spec);

enum class FaultAction : uint8_t { kSend, kDrop };

struct InjectedCounts {
  uint32_t dropped = 0;
  uint32_t corrupted = 0;
  uint32_t delayed = 0;
};

// Decides the fate of each transmission; deterministic for a plan's seed.
class FaultInjector {
 public:
  explicit FaultInjector(const FaultPlan& plan);
  // May corrupt `frame` in place; returns whether to send it and after how many ms.
  FaultAction apply(std::vector<uint8_t>* frame, uint32_t* delay_ms);
  const InjectedCounts& counts() const { return counts_; }

 private:
  bool chance(double p);
  FaultPlan plan_;
  Rng rng_;
  InjectedCounts counts_;
};

}  // namespace gpsplace::hil
