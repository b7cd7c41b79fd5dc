#pragma once
// The paper's linear-Gaussian experiments as training runs of `gpsplace train` followed by a
// noise-free `gpsplace eval`: Table II (weight forms, peg), Fig. 4 (learning curves of the
// hanger, book and peg tasks), Table V (three positions each of peg and book) and Table VI
// (book attitude error). Each (task, variant, seed) is one run directory under DIR/runs/.
#include <map>
#include <string>
#include <vector>

#include "reproduce/job_pool.hpp"

namespace gpsplace::host {

struct ReproduceOptions {
  std::string out_dir;
  std::string config_dir;       // host/configs of the source tree
  bool quick = false;
  std::vector<std::string> only;  // empty = every experiment
  int jobs = 2;
};

bool experiment_selected(const ReproduceOptions& o, const std::string& name);

// One training run and its evaluation.
struct LgRun {
  std::string task;     // peg, book, hanger
  std::string weights;  // paper, linear, constant (cost.weights of the run's config)
  int seed = 1;
  int iterations = 0;
  std::string dir;      // DIR/runs/<task>_<weights>_s<seed>
  // Filled after the run:
  bool ok = false;
  std::string error;
  std::vector<double> final_error_cm;        // per condition, noise-free eval
  std::vector<double> final_attitude_deg;    // per condition (book), else empty
  std::vector<bool> final_success;
  std::vector<std::vector<double>> eval_curve_cm;  // [iteration][condition], noise-free
  std::vector<int> samples_per_iteration;          // samples used to train the evaluated controller
  std::vector<int> samples_until_success;          // per condition, −1 = never
  double wall_seconds = 0.0;
};

// cost.weights of the task's shipped config (host/configs/<task>.yaml; "paper" where the key is
// absent). Fig. 4 and Tables V and VI run each task as its config ships it: the peg and the
// hanger with eq. 8's weights, the book with constant ones (see book.yaml for why).
std::string config_weights(const ReproduceOptions& o, const std::string& task);

// The runs the selected experiments need (deduplicated: the paper-weight peg runs serve
// Table II, Fig. 4 and Table V).
std::vector<LgRun> plan_lg_runs(const ReproduceOptions& o);

// Writes each run's config, trains and evaluates them (options.jobs processes at a time) and
// reads the results back into the runs.
void execute_lg_runs(const ReproduceOptions& o, const std::string& program, std::vector<LgRun>& runs);

}  // namespace gpsplace::host
