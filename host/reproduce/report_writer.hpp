#pragma once
// Writes the reproduction report: DIR/report.md (each table with the paper's values and ours
// side by side), DIR/<table>.csv and DIR/<figure>.png/.svg (gnuplot).
#include <string>
#include <vector>

namespace gpsplace::host {

struct MeanStd {
  double mean = 0.0;
  double std = 0.0;
  int count = 0;
};

MeanStd mean_std(const std::vector<double>& values);

// One learning curve: x (samples per condition) and the mean ± std of the distance (cm).
struct Curve {
  std::string label;
  std::vector<double> x;
  std::vector<MeanStd> y;
};

class ReportWriter {
 public:
  explicit ReportWriter(std::string dir);
  void heading(const std::string& text);
  void paragraph(const std::string& text);
  // A markdown table, also written as DIR/<csv_name>.csv (same header and rows).
  void table(const std::string& csv_name, const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows);
  // A learning-curve figure DIR/<name>.png and .svg with error bars (one standard deviation);
  // `hline` > 0 draws a dashed reference line (e.g. a tolerance). Returns false (and notes it in
  // the report) if gnuplot fails.
  bool figure(const std::string& name, const std::string& title, const std::string& ylabel,
              const std::vector<Curve>& curves, double hline = 0.0, bool log_y = false);
  // Writes report.md; returns its path.
  std::string finish();

 private:
  std::string dir_;
  std::string md_;
};

std::string fmt(double v, int decimals = 2);

}  // namespace gpsplace::host
