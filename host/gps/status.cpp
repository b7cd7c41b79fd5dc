#include "status.hpp"

namespace gpsplace::gps {

const char* status_name(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kInvalidInput: return "invalid input";
    case Status::kNotPositiveDefinite: return "not positive definite";
    case Status::kDegenerateFit: return "degenerate fit";
  }
  return "unknown status";
}

}  // namespace gpsplace::gps
