#pragma once
// Outcome of every fallible guided-policy-search routine. Solvers never throw: they return
// one of these and leave their outputs in a documented state.
namespace gpsplace::gps {

enum class Status {
  kOk = 0,
  kInvalidInput,          // sizes inconsistent, empty batch, non-finite entries in the inputs
  kNotPositiveDefinite,   // a Cholesky factorisation met a matrix that is not positive definite
  kDegenerateFit,         // a statistical fit produced non-finite values or collapsed
};

// A short lowercase name for messages, e.g. "not positive definite".
const char* status_name(Status status);

}  // namespace gpsplace::gps
