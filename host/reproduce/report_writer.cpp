#include "reproduce/report_writer.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace gpsplace::host {

MeanStd mean_std(const std::vector<double>& values) {
  MeanStd r;
  r.count = static_cast<int>(values.size());
  if (values.empty()) return r;
  for (double v : values) r.mean += v;
  r.mean /= r.count;
  for (double v : values) r.std += (v - r.mean) * (v - r.mean);
  r.std = r.count > 1 ? std::sqrt(r.std / (r.count - 1)) : 0.0;
  return r;
}

std::string fmt(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

ReportWriter::ReportWriter(std::string dir) : dir_(std::move(dir)) {}

void ReportWriter::heading(const std::string& text) { md_ += "\n## " + text + "\n\n"; }

void ReportWriter::paragraph(const std::string& text) { md_ += text + "\n\n"; }

void ReportWriter::table(const std::string& csv_name, const std::vector<std::string>& header,
                         const std::vector<std::vector<std::string>>& rows) {
  std::ofstream csv(dir_ + "/" + csv_name + ".csv");
  auto line = [](const std::vector<std::string>& cells, const std::string& sep) {
    std::string s;
    for (size_t i = 0; i < cells.size(); ++i) s += (i ? sep : "") + cells[i];
    return s;
  };
  // RFC 4180: a cell holding a comma, quote or line break is quoted, its quotes doubled.
  auto csv_line = [](const std::vector<std::string>& cells) {
    std::string s;
    for (size_t i = 0; i < cells.size(); ++i) {
      const std::string& c = cells[i];
      if (i) s += ",";
      if (c.find_first_of(",\"\n") == std::string::npos) {
        s += c;
        continue;
      }
      s += '"';
      for (char ch : c) s += ch == '"' ? std::string("\"\"") : std::string(1, ch);
      s += '"';
    }
    return s;
  };
  csv << csv_line(header) << "\n";
  md_ += "| " + line(header, " | ") + " |\n|";
  for (size_t i = 0; i < header.size(); ++i) md_ += "---|";
  md_ += "\n";
  for (const auto& r : rows) {
    csv << csv_line(r) << "\n";
    md_ += "| " + line(r, " | ") + " |\n";
  }
  md_ += "\n(`" + csv_name + ".csv`)\n\n";
}

bool ReportWriter::figure(const std::string& name, const std::string& title, const std::string& ylabel,
                          const std::vector<Curve>& curves, double hline, bool log_y) {
  const std::string data = dir_ + "/" + name + ".dat";
  {
    std::ofstream d(data);
    for (const Curve& c : curves) {
      d << "# " << c.label << "\n";
      for (size_t i = 0; i < c.x.size(); ++i) d << c.x[i] << " " << c.y[i].mean << " " << c.y[i].std << "\n";
      d << "\n\n";
    }
  }
  std::string plots;
  for (size_t i = 0; i < curves.size(); ++i) {
    plots += std::string(i ? ", " : "") + "'" + data + "' index " + std::to_string(i) +
             " using 1:2:3 with yerrorlines lw 2 pt 7 ps 0.8 title '" + curves[i].label + "'";
  }
  if (hline > 0.0) plots += ", " + fmt(hline, 4) + " with lines dt 2 lc rgb 'gray40' title 'tolerance'";
  const std::string script = dir_ + "/" + name + ".gp";
  {
    std::ofstream g(script);
    g << "set title '" << title << "'\nset xlabel 'samples per condition'\nset ylabel '" << ylabel << "'\n"
      << "set grid\nset key top right\n" << (log_y ? "set logscale y\n" : "")
      << "set terminal pngcairo size 900,560 font 'Sans,11'\nset output '" << dir_ << "/" << name << ".png'\n"
      << "plot " << plots << "\n"
      << "set terminal svg size 900,560\nset output '" << dir_ << "/" << name << ".svg'\nreplot\n";
  }
  const int rc = std::system(("gnuplot '" + script + "' 2>'" + dir_ + "/" + name + ".gnuplot.log'").c_str());
  if (rc != 0) {
    md_ += "(figure " + name + " could not be drawn: gnuplot failed, see " + name + ".gnuplot.log)\n\n";
    return false;
  }
  md_ += "![" + title + "](" + name + ".png)\n\n(`" + name + ".png`, `" + name + ".svg`, data `" + name + ".dat`)\n\n";
  return true;
}

std::string ReportWriter::finish() {
  const std::string path = dir_ + "/report.md";
  std::ofstream(path) << md_;
  return path;
}

}  // namespace gpsplace::host
