#pragma once
// The output directory of `gpsplace train`: controller.blob (rewritten after every good
// iteration, atomically: temporary file, fsync, rename — a crash or SIGINT never leaves a
// partial blob), log.csv (one row per iteration) and summary.json (at the end).
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "train/lg_trainer.hpp"

namespace gpsplace::host {

// Writes `text` to `path` atomically (write_blob_file_atomic); throws naming the path.
void write_text_file_atomic(const std::string& path, const std::string& text);

class RunDirectory {
 public:
  // Creates `dir` (and parents). `blob_name` is e.g. "controller.blob".
  RunDirectory(std::string dir, std::string blob_name, int conditions);

  void record_iteration(const IterationStats& stats, const std::vector<uint8_t>& blob);
  void write_summary(const TrainConfig& config, const TrainResult& result, double wall_seconds);
  const std::string& blob_path() const { return blob_path_; }

 private:
  std::string dir_;
  std::string blob_path_;
  std::ofstream log_;
};

}  // namespace gpsplace::host
