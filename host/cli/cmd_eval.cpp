// `gpsplace eval --blob FILE --task peg [--config FILE] [--condition I] [--runs N] [--noise]
//                [--seed S] [--trace FILE.csv] [--object-trace FILE.csv] [--json]
//                [--policy lg|cnn] [--quant int8|float] [--target x,y,z]... [--targets FILE]`
// --policy cnn runs the blob's CNN (train/cnn_evaluate.hpp), at the conditions or at free
// targets (base frame, m); --quant asserts the blob's CNN format.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "blob/blob_writer.hpp"
#include "commands.hpp"
#include "input_errors.hpp"
#include "config/yaml_section.hpp"
#include "sim/errors.hpp"
#include "train/cnn_evaluate.hpp"
#include "train/evaluate.hpp"
#include "train/run_directory.hpp"
#include "train/train_config.hpp"

namespace gpsplace::cli {

namespace {
// The trace files the options name (none when empty), then the report.
struct TracePaths {
  std::string setpoints, object_path;
};
int print_report(const host::EvalReport& report, bool json, const TracePaths& traces);
}  // namespace

int run_eval(int argc, char** argv) {
  CLI::App app{"Evaluate a blob's controllers on the simulated arm"};
  std::string blob_path, task = "peg", config_path;
  TracePaths traces;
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
  app.add_option("--trace", traces.setpoints, "write the commanded joint positions per step (CSV)");
  app.add_option("--object-trace", traces.object_path,
                 "write the object's offset from its target (cm) at every state of every run (CSV)");
  app.add_flag("--json", json, "print the report as JSON");
  std::string policy = "lg", quant, targets_path;
  std::vector<std::string> target_texts;
  app.add_option("--policy", policy, "lg (TVLG controllers) or cnn (the blob's CNN policy)")
      ->check(CLI::IsMember({"lg", "cnn"}));
  app.add_option("--quant", quant, "with --policy cnn: the CNN format the blob must hold (int8 or float)")
      ->check(CLI::IsMember({"int8", "float"}));
  app.add_option("--target", target_texts, "with --policy cnn: a target x,y,z (m, base frame); repeatable");
  app.add_option("--targets", targets_path, "with --policy cnn: a file of targets, one x,y,z per line");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return run_reporting_errors("eval", 2, [&]() -> int {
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
    if (policy == "lg" && (!quant.empty() || !target_texts.empty() || !targets_path.empty())) {
      std::fprintf(stderr, "gpsplace eval: --quant, --target and --targets need --policy cnn\n");
      return 2;
    }
    if (policy == "cnn") {
      if (noise) {
        std::fprintf(stderr, "gpsplace eval: --noise is for --policy lg (the deployed CNN runs noise-free)\n");
        return 2;
      }
      host::CnnEvalOptions cnn_options;
      if (condition >= 0) cnn_options.conditions.push_back(condition);
      for (const std::string& text : target_texts) {
        std::string t = text;
        for (char& c : t)
          if (c == ',') c = ' ';
        std::istringstream in(t);
        Eigen::Vector3d v;
        std::string rest;
        if (!(in >> v[0] >> v[1] >> v[2]) || (in >> rest) || !v.allFinite()) {
          std::fprintf(stderr, "gpsplace eval: --target '%s': expected x,y,z in metres\n", text.c_str());
          return 2;
        }
        cnn_options.targets.push_back(v);
      }
      if (!targets_path.empty()) {
        const auto more = host::read_targets_file(targets_path);
        cnn_options.targets.insert(cnn_options.targets.end(), more.begin(), more.end());
      }
      if (!cnn_options.targets.empty() && condition >= 0) {
        std::fprintf(stderr, "gpsplace eval: give --condition or targets, not both\n");
        return 2;
      }
      cnn_options.runs = runs;
      cnn_options.seed = seed;
      cnn_options.quant = quant;
      const host::EvalReport report = host::evaluate_cnn(blob.view, config.plant, config.task, cnn_options);
      return print_report(report, json, traces);
    }
    host::EvalOptions options;
    if (condition >= 0) options.conditions.push_back(condition);
    options.runs = runs;
    options.noise = noise;
    options.seed = seed;
    const host::EvalReport report = host::evaluate_tvlg(blob.view, config.plant, config.task, options);
    return print_report(report, json, traces);
  });
}

namespace {

int print_report(const host::EvalReport& report, bool json, const TracePaths& traces) {
  if (!traces.setpoints.empty()) {
    std::vector<Eigen::MatrixXd> setpoints;
    for (const auto& r : report.runs) setpoints.push_back(r.setpoints);
    host::write_text_file_atomic(traces.setpoints, host::setpoint_trace_csv(setpoints));
  }
  if (!traces.object_path.empty()) host::write_text_file_atomic(traces.object_path, host::object_path_csv(report));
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
}

}  // namespace

}  // namespace gpsplace::cli
