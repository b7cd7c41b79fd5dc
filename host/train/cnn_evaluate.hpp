#pragma once
// `gpsplace eval --policy cnn`: runs a blob's CNN policy (float32 or int8, whatever the blob's
// CNN section holds) through the runtime on the plant, noise-free, at the plant's conditions or
// at any targets (sim::Plant::reset_to_target: the interior test points of the paper's Table VII
// protocol), and reports the same metrics and JSON as the LG evaluation (evaluate.hpp) with
// policy "cnn". Success is the task's: tolerance on the placement error and the constraint.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gpsplace/blob_view.hpp"
#include "sim/scene_config.hpp"
#include "train/evaluate.hpp"

namespace gpsplace::host {

struct CnnEvalOptions {
  std::vector<int> conditions;               // plant conditions (used when `targets` is empty)
  std::vector<Eigen::Vector3d> targets;      // free targets (anchor, base frame, m); runs get condition −1
  int runs = 1;
  uint64_t seed = 1;
  std::string quant;                         // "", "float" or "int8": the CNN format the blob must hold
};

// Throws std::runtime_error when the blob has no CNN, its format differs from options.quant,
// its CNN does not fit the camera or arm, or a condition is out of range / has another target.
EvalReport evaluate_cnn(const BlobView& blob, const sim::PlantConfig& plant_config,
                        const sim::TaskConfig& task_config, const CnnEvalOptions& options);

// "float" or "int8".
const char* cnn_format_name(const BlobView& blob);

// Targets from a text file: one "x, y, z" (m, base frame; commas or blanks) per line, '#'
// comments and blank lines ignored. Throws std::runtime_error naming the file and line.
std::vector<Eigen::Vector3d> read_targets_file(const std::string& path);

// `count` points drawn uniformly (std::mt19937_64 seeded with `seed`) inside the square of side
// `side` centred at `center`, in its horizontal plane: the CNN test points of Table VII.
std::vector<Eigen::Vector3d> random_square_points(const Eigen::Vector3d& center, double side, int count,
                                                  uint64_t seed);

}  // namespace gpsplace::host
