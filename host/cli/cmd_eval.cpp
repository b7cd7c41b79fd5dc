// `gpsplace eval --blob FILE --task peg [--config FILE] [--condition I] [--runs N] [--noise]
//                [--seed S] [--trace FILE.csv] [--json]`
#include <cstdio>
#include <fstream>
#include <vector>

#include <CLI/CLI.hpp>

#include "blob/blob_writer.hpp"
#include "commands.hpp"
#include "config/yaml_section.hpp"
#include "sim/errors.hpp"
#include "train/evaluate.hpp"
#include "train/run_directory.hpp"
#include "train/train_config.hpp"

namespace gpsplace::cli {

int run_eval(int argc, char** argv) {
  CLI::App app{"Evaluate a blob's controllers on the simulated arm"};
  std::string blob_path, task = "peg", config_path, trace_path;
  int condition = -1, runs = 1;
  uint64_t seed = 1;
  bool noise = false, json = false;
  app.add_option("--blob", blob_path, "parameter blob")->required();
  app.add_option("--task", task, "peg, book or hanger (default config of that task)");
  app.add_option("--config", config_path, "training config the blob was trained with (overrides --task)");
  app.add_option("--condition", condition, "one condition (default: every condition of the blob)");
  app.add_option("--runs", runs, "runs per condition")->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "seed of the runs (plant and noise)");
  app.add_flag("--noise", noise, "sample the controllers' exploration noise");
  app.add_option("--trace", trace_path, "write the commanded joint positions per step (CSV)");
  app.add_flag("--json", json, "print the report as JSON");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    host::TrainConfig config =
        config_path.empty() ? host::default_train_config(task) : host::load_train_config(config_path);
    host::ValidatedBlob blob;
    std::string message;
    if (!host::read_blob_file(blob_path, &blob, &message)) {
      std::fprintf(stderr, "gpsplace eval: %s\n", message.c_str());
      return 2;
    }
    if (blob.status != Status::kOk) {
      std::fprintf(stderr, "gpsplace eval: %s: invalid blob: %s\n", blob_path.c_str(),
                   host::describe_blob_error(blob.error).c_str());
      return 2;
    }
    host::EvalOptions options;
    if (condition >= 0) options.conditions.push_back(condition);
    options.runs = runs;
    options.noise = noise;
    options.seed = seed;
    const host::EvalReport report = host::evaluate_tvlg(blob.view, config.plant, config.task, options);
    if (!trace_path.empty()) {
      std::vector<Eigen::MatrixXd> setpoints;
      for (const auto& r : report.runs) setpoints.push_back(r.setpoints);
      host::write_text_file_atomic(trace_path, host::setpoint_trace_csv(setpoints));
    }
    if (json) {
      std::printf("%s\n", host::eval_report_json(report).c_str());
    } else {
      for (const auto& r : report.runs) {
        std::printf("condition %d  target (%.3f, %.3f, %.3f) m  error %.3f cm", r.condition, r.target[0],
                    r.target[1], r.target[2], r.placement_error_cm);
        if (r.has_attitude) std::printf("  attitude %.2f deg", r.attitude_error_deg);
        std::printf("  %s\n", r.success ? "success" : (r.constraint_ok ? "outside tolerance" : "constraint violated"));
      }
      std::printf("mean placement error %.3f cm, success rate %.0f %%\n", report.mean_placement_error_cm,
                  100.0 * report.success_rate);
    }
    return 0;
  } catch (const sim::ModelError& e) {
    std::fprintf(stderr, "gpsplace eval: %s\n", e.what());
    return 2;
  } catch (const sim::ConfigError& e) {
    std::fprintf(stderr, "gpsplace eval: %s\n", e.what());
    return 2;
  } catch (const host::ConfigError& e) {
    std::fprintf(stderr, "gpsplace eval: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpsplace eval: %s\n", e.what());
    return 2;
  }
}

}  // namespace gpsplace::cli
