// `gpsplace reproduce --out DIR [--quick] [--only table2,fig4,...] [--jobs N]`: the paper's
// experiments, our numbers beside the paper's, in DIR/report.md with CSVs and figures.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "reproduce/cnn_experiments.hpp"
#include "reproduce/job_pool.hpp"
#include "reproduce/lg_experiments.hpp"
#include "reproduce/paper_values.hpp"
#include "reproduce/report_writer.hpp"

namespace gpsplace::cli {

namespace {

using host::Curve;
using host::fmt;
using host::LgRun;
using host::MeanStd;

std::vector<const LgRun*> select(const std::vector<LgRun>& runs, const std::string& task, const std::string& weights) {
  std::vector<const LgRun*> out;
  for (const LgRun& r : runs) {
    if (r.ok && r.task == task && r.weights == weights) out.push_back(&r);
  }
  return out;
}

// Mean ± std over runs of the final error at condition m.
MeanStd final_error(const std::vector<const LgRun*>& runs, size_t m) {
  std::vector<double> v;
  for (const LgRun* r : runs) {
    if (m < r->final_error_cm.size()) v.push_back(r->final_error_cm[m]);
  }
  return host::mean_std(v);
}

std::string cell(const MeanStd& s) { return s.count == 0 ? "n/a" : fmt(s.mean) + " ± " + fmt(s.std); }

// Learning curve over runs: at each iteration the noise-free final distance, averaged over
// conditions and runs (mean ± std over all run×condition values). `curve` and `samples` name the
// run type's per-iteration distances and sample counts.
template <typename Run>
Curve curve_over_runs(const std::vector<const Run*>& runs, const std::string& label,
                      std::vector<std::vector<double>> Run::*curve, std::vector<int> Run::*samples) {
  Curve c;
  c.label = label;
  if (runs.empty()) return c;
  for (size_t i = 0; i < (runs[0]->*curve).size(); ++i) {
    std::vector<double> v;
    for (const Run* r : runs) {
      if (i < (r->*curve).size()) v.insert(v.end(), (r->*curve)[i].begin(), (r->*curve)[i].end());
    }
    c.x.push_back((runs[0]->*samples)[i]);
    c.y.push_back(host::mean_std(v));
  }
  return c;
}

Curve learning_curve(const std::vector<const LgRun*>& runs, const std::string& label) {
  return curve_over_runs(runs, label, &LgRun::eval_curve_cm, &LgRun::samples_per_iteration);
}

std::string list_errors(const std::vector<LgRun>& runs) {
  std::string s;
  for (const LgRun& r : runs) {
    if (!r.ok) s += "- " + r.dir + ": " + r.error + "\n";
  }
  return s;
}

std::vector<const host::CnnRun*> select_cnn(const std::vector<host::CnnRun>& runs, const std::string& config,
                                           const std::string& sampling) {
  std::vector<const host::CnnRun*> out;
  for (const auto& r : runs) {
    if (r.ok && r.config == config && r.sampling == sampling) out.push_back(&r);
  }
  return out;
}

Curve cnn_curve(const std::vector<const host::CnnRun*>& runs, const std::string& label) {
  return curve_over_runs(runs, label, &host::CnnRun::curve_cm, &host::CnnRun::samples);
}

std::string successes(const std::vector<int>& s, size_t i, int runs) {
  return i < s.size() ? std::to_string(s[i]) + "/" + std::to_string(runs) : "not run";
}

void write_cnn_sections(const host::ReproduceOptions& o, const std::vector<host::CnnRun>& runs,
                        host::ReportWriter& report) {
  const std::string fast = "peg_cnn_fast.yaml";
  const auto eg = select_cnn(runs, fast, "epsilon_greedy");
  if (host::experiment_selected(o, "table3") || host::experiment_selected(o, "table4") ||
      host::experiment_selected(o, "fig3") || host::experiment_selected(o, "fig9") ||
      host::experiment_selected(o, "table7")) {
    report.paragraph("CNN experiments: `host/configs/peg_cnn_fast.yaml` (Table I layers on a 64×64 camera image "
                     "instead of 200×200, for time on two cores; `peg_cnn.yaml` is the 200×200 configuration), "
                     "trained by BADMM guided policy search at the 4 vertices of a 20 cm square, " +
                     std::string(o.quick ? "1 seed, 2 iterations of 25 Adam steps per policy step" : "3 seeds") +
                     "; distances are the CNN policy's noise-free final distance at the training vertices.");
  }
  if (host::experiment_selected(o, "table3")) {
    report.heading("Table III — placement error under different sampling methods (cm), CNN policy");
    const auto orig = select_cnn(runs, fast, "controller");
    std::vector<std::vector<std::string>> rows;
    const char* labels[2] = {"Default (N controller samples)", "This paper (ε-greedy, ε = 0.95)"};
    const std::vector<const host::CnnRun*>* sets[2] = {&orig, &eg};
    const double* paper[2] = {host::paper::kTable3Default, host::paper::kTable3EpsilonGreedy};
    for (int k = 0; k < 2; ++k) {
      std::vector<std::string> row{labels[k]};
      for (size_t m = 0; m < 4; ++m) {
        std::vector<double> v;
        for (const host::CnnRun* r : *sets[k]) {
          if (m < r->final_cnn_error_cm.size()) v.push_back(r->final_cnn_error_cm[m]);
        }
        row.push_back(cell(host::mean_std(v)) + " (paper " + fmt(paper[k][m]) + ")");
      }
      rows.push_back(row);
    }
    report.table("table3", {"sampling", "position 1", "position 2", "position 3", "position 4"}, rows);
  }
  if (host::experiment_selected(o, "table4")) {
    report.heading("Table IV — trajectories sampled by the controller and by the CNN policy");
    std::vector<std::vector<std::string>> rows;
    int total_c = 0, total_n = 0;
    for (size_t i = 0; i < eg.size(); ++i) {
      const int c = eg[i]->controller_trajectories, n = eg[i]->cnn_trajectories;
      total_c += c;
      total_n += n;
      const int pc = i < 5 ? host::paper::kTable4Controller[i] : 0, pn = i < 5 ? host::paper::kTable4Cnn[i] : 0;
      rows.push_back({"run " + std::to_string(i + 1), std::to_string(c), std::to_string(n),
                      fmt(c + n > 0 ? 100.0 * n / (c + n) : 0.0, 1) + " %",
                      std::to_string(pc) + " / " + std::to_string(pn) + " (" + fmt(100.0 * pn / (pc + pn), 1) + " %)"});
    }
    rows.push_back({"total", std::to_string(total_c), std::to_string(total_n),
                    fmt(total_c + total_n > 0 ? 100.0 * total_n / (total_c + total_n) : 0.0, 1) + " %",
                    "536 / 264 (33.0 %)"});
    report.table("table4", {"run", "controller", "CNN policy", "ratio of CNN", "paper (controller / CNN)"}, rows);
  }
  if (host::experiment_selected(o, "fig3")) {
    report.heading("Fig. 3 — CNN learning curves with and without FC1 (section IV.A.3 variant)");
    const std::vector<Curve> curves{cnn_curve(select_cnn(runs, "peg_cnn_iva3.yaml", "epsilon_greedy"), "with FC1 (15)"),
                                    cnn_curve(select_cnn(runs, "peg_cnn_nofc1.yaml", "epsilon_greedy"), "without FC1")};
    report.figure("fig3", "CNN policy with and without FC1 (mean ± 1 std)", "distance to target (cm)", curves, 0.0, true);
    std::vector<std::vector<std::string>> rows;
    for (const Curve& c : curves)
      for (size_t i = 0; i < c.x.size(); ++i) rows.push_back({c.label, fmt(c.x[i], 0), fmt(c.y[i].mean, 4), fmt(c.y[i].std, 4)});
    report.table("fig3", {"variant", "samples", "mean_cm", "std_cm"}, rows);
  }
  if (host::experiment_selected(o, "fig9")) {
    report.heading("Fig. 9 — CNN policy learning curve, UR10 peg task");
    const std::vector<Curve> curves{cnn_curve(eg, "CNN policy (Table I)")};
    report.figure("fig9", "CNN policy learning curve (mean ± 1 std)", "distance to target (cm)", curves, 0.0, true);
    std::vector<std::vector<std::string>> rows;
    for (size_t i = 0; i < curves[0].x.size(); ++i)
      rows.push_back({fmt(curves[0].x[i], 0), fmt(curves[0].y[i].mean, 4), fmt(curves[0].y[i].std, 4)});
    report.table("fig9", {"samples", "mean_cm", "std_cm"}, rows);
  }
  if (host::experiment_selected(o, "table7")) {
    report.heading("Table VII — CNN policy at the training vertices and at 5 random interior test points");
    // One trained policy, as in the paper: the lowest seed's generalisation run.
    const host::CnnRun* g = nullptr;
    for (const auto& r : runs) {
      if (r.ok && r.with_generalisation && (g == nullptr || r.seed < g->seed)) g = &r;
    }
    if (g == nullptr) {
      report.paragraph("The generalisation run did not complete (see the failures above).");
      return;
    }
    auto error_cm = [](const std::vector<double>& e, size_t i) { return i < e.size() ? fmt(e[i], 2) : "n/a"; };
    std::vector<std::vector<std::string>> rows;
    for (int m = 0; m < 4; ++m)
      rows.push_back({"train " + std::to_string(m + 1), successes(g->train_successes_float, m, 5),
                      error_cm(g->train_error_cm_float, m), successes(g->train_successes_int8, m, 5),
                      error_cm(g->train_error_cm_int8, m), std::to_string(host::paper::kTable7Train[m]) + "/5"});
    for (int m = 0; m < 5; ++m)
      rows.push_back({"test " + std::to_string(m + 1), successes(g->test_successes_float, m, 5),
                      error_cm(g->test_error_cm_float, m), successes(g->test_successes_int8, m, 5),
                      error_cm(g->test_error_cm_int8, m), std::to_string(host::paper::kTable7Test[m]) + "/5"});
    report.table("table7", {"position", "ours float CNN", "float error (cm)", "ours int8 CNN", "int8 error (cm)", "paper"},
                 rows);
    report.paragraph("Policy: the seed-" + std::to_string(g->seed) +
                     " run. Test points: `table7_targets.txt`. Success is the task's constraint and 1 cm tolerance. "
                     "Noise-free CNN runs are deterministic, so the 5 runs at a position agree (the error is theirs).");
  }
}

}  // namespace

int run_reproduce(int argc, char** argv) {
  CLI::App app{"Reproduce the paper's tables and figures beside the paper's numbers"};
  host::ReproduceOptions o;
  std::string only;
  o.config_dir = GPSPLACE_CONFIG_DIR;
  app.add_option("--out", o.out_dir, "output directory: report.md, <table>.csv, <figure>.png/.svg")->required();
  app.add_flag("--quick", o.quick, "reduced protocol (1 seed, 2-3 iterations, 25 Adam steps per CNN policy step) for CI");
  app.add_option("--only", only, "comma-separated subset: table2,table3,table4,table5,table6,table7,fig3,fig4,fig9");
  app.add_option("--jobs", o.jobs, "training runs in parallel (processes)")->check(CLI::Range(1, 64));
  app.add_option("--configs", o.config_dir, "folder of the task configs (default: the source tree's host/configs)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const std::vector<std::string> known{"table2", "table3", "table4", "table5", "table6", "table7", "fig3", "fig4", "fig9"};
  std::stringstream ss(only);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) continue;
    if (std::find(known.begin(), known.end(), item) == known.end()) {
      std::fprintf(stderr, "gpsplace reproduce: --only: unknown experiment '%s' (known: table2..table7, fig3, fig4, fig9)\n",
                   item.c_str());
      return 2;
    }
    o.only.push_back(item);
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "gpsplace reproduce: %s: cannot create: %s\n", o.out_dir.c_str(), ec.message().c_str());
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  std::vector<LgRun> runs = host::plan_lg_runs(o);
  std::vector<host::CnnRun> cnn_runs = host::plan_cnn_runs(o);
  std::fprintf(stderr, "gpsplace reproduce: %zu linear-Gaussian and %zu CNN training runs, %d at a time\n",
               runs.size(), cnn_runs.size(), o.jobs);
  try {
    host::execute_lg_runs(o, host::self_executable(), runs);
    host::execute_cnn_runs(o, host::self_executable(), cnn_runs);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpsplace reproduce: %s\n", e.what());
    return 1;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // Fig. 4 and Tables V–VI use each task's runs under its shipped config's weights.
  std::map<std::string, std::string> shipped_weights;
  for (const char* task : {"peg", "book", "hanger"}) shipped_weights[task] = host::config_weights(o, task);
  host::ReportWriter report(o.out_dir);
  report.paragraph(std::string("# Reproduction of the paper's experiments\n\nProtocol: ") +
                   (o.quick ? "**quick** (1 seed per experiment, 3 GPS iterations; for CI, not for conclusions)"
                            : "full (5 training runs with seeds 1–5 per experiment, the configs' iteration counts)") +
                   ". Every run trains one linear-Gaussian controller per target position with `gpsplace train` "
                   "(N = 5 samples per condition and iteration, executed through the runtime from the blob), then "
                   "`gpsplace eval` runs the final controllers once without noise (noise-free runs are "
                   "deterministic, so repeating them gives the same number); the table entries are the mean ± one "
                   "standard deviation over the training runs. Our plant is an ODE simulation of a UR10 from URDF "
                   "with our own fixtures (`host/configs/*.yaml`), not the paper's MuJoCo peg model (Tables II–IV) "
                   "or its Gazebo scenes (Tables V–VII, Fig. 4), so positions are numbered as in our configs and "
                   "absolute errors are comparable in kind, not in detail. Fig. 4 and Tables V–VI run each task "
                   "with its config's time weights (`cost.weights`: peg `" + shipped_weights["peg"] +
                   "`, hanger `" + shipped_weights["hanger"] + "`, book `" + shipped_weights["book"] +
                   "`; `paper` is eq. 8, and `book.yaml` says why the book's differ). Wall time: " + fmt(wall, 0) +
                   " s with " +
                   std::to_string(o.jobs) + " parallel runs.");
  std::string failures = list_errors(runs);
  for (const host::CnnRun& r : cnn_runs) {
    if (!r.ok) failures += "- " + r.dir + ": " + r.error + "\n";
  }
  if (!failures.empty()) report.paragraph("Runs that failed:\n\n" + failures);

  if (host::experiment_selected(o, "table2")) {
    report.heading("Table II — placement error under different weights (cm), peg insertion");
    const char* names[3] = {"constant", "linear", "paper"};
    const char* labels[3] = {"Default (constant)", "Linear", "This paper (eqs. 8–9)"};
    const double* paper[3] = {host::paper::kTable2Default, host::paper::kTable2Linear, host::paper::kTable2Paper};
    std::vector<std::vector<std::string>> rows;
    for (int w = 0; w < 3; ++w) {
      const auto sel = select(runs, "peg", names[w]);
      std::vector<std::string> row{labels[w]};
      for (size_t m = 0; m < 4; ++m) row.push_back(cell(final_error(sel, m)) + " (paper " + fmt(paper[w][m]) + ")");
      rows.push_back(row);
    }
    report.table("table2", {"weights", "position 1", "position 2", "position 3", "position 4"}, rows);
  }
  if (host::experiment_selected(o, "table5")) {
    report.heading("Table V — placement error at three positions (cm)");
    std::vector<std::vector<std::string>> rows;
    const auto peg = select(runs, "peg", shipped_weights["peg"]);
    const auto book = select(runs, "book", shipped_weights["book"]);
    for (size_t m = 0; m < 3; ++m)
      rows.push_back({"peg insertion", std::to_string(m + 1), cell(final_error(peg, m)), fmt(host::paper::kTable5Peg[m])});
    for (size_t m = 0; m < 3; ++m)
      rows.push_back({"book placement", std::to_string(m + 1), cell(final_error(book, m)), fmt(host::paper::kTable5Book[m])});
    report.table("table5", {"task", "position", "ours", "paper"}, rows);
  }
  if (host::experiment_selected(o, "table6")) {
    report.heading("Table VI — book attitude error (degrees)");
    std::vector<std::vector<std::string>> rows;
    const auto book = select(runs, "book", shipped_weights["book"]);
    const char* attitudes[3] = {"30°", "60°", "90°"};
    for (size_t m = 0; m < 3; ++m) {
      std::vector<double> v;
      for (const LgRun* r : book) {
        if (m < r->final_attitude_deg.size()) v.push_back(r->final_attitude_deg[m]);
      }
      rows.push_back({attitudes[m], cell(host::mean_std(v)), fmt(host::paper::kTable6AttitudeDeg[m])});
    }
    report.table("table6", {"target attitude", "ours (deg)", "paper (deg)"}, rows);
  }
  if (host::experiment_selected(o, "fig4")) {
    report.heading("Fig. 4 — learning curves of the hanger, book and peg tasks");
    std::vector<Curve> curves;
    std::vector<std::vector<std::string>> rows;
    for (const char* task : {"hanger", "book", "peg"}) {
      const auto sel = select(runs, task, shipped_weights[task]);
      curves.push_back(learning_curve(sel, task));
      std::vector<double> first;
      int never = 0;
      for (const LgRun* r : sel) {
        for (int s : r->samples_until_success) {
          if (s >= 0) first.push_back(s);
          else ++never;
        }
      }
      const MeanStd f = host::mean_std(first);
      rows.push_back({task, f.count ? fmt(f.mean, 1) + " ± " + fmt(f.std, 1) : "none succeeded", std::to_string(never),
                      std::to_string(host::paper::kFig4SamplesToConstraint)});
    }
    report.figure("fig4", "Learning curves (noise-free final distance, mean ± 1 std)", "distance to target (cm)",
                  curves, 0.0, true);
    report.paragraph("Samples per condition until the noise-free controller first met the task's constraint and "
                     "tolerance (success), over all runs and positions:");
    report.table("fig4_samples_to_success", {"task", "samples (mean ± std)", "positions never successful", "paper"}, rows);
    std::vector<std::vector<std::string>> curve_rows;
    for (const Curve& c : curves) {
      for (size_t i = 0; i < c.x.size(); ++i)
        curve_rows.push_back({c.label, fmt(c.x[i], 0), fmt(c.y[i].mean, 4), fmt(c.y[i].std, 4)});
    }
    report.table("fig4_curves", {"task", "samples", "mean_cm", "std_cm"}, curve_rows);
  }
  write_cnn_sections(o, cnn_runs, report);
  const std::string path = report.finish();
  std::printf("wrote %s (%.0f s)\n", path.c_str(), wall);
  return failures.empty() ? 0 : 1;
}

}  // namespace gpsplace::cli
