#include "cnn/int8_action_error.hpp"

#include <algorithm>
#include <cmath>

#include "cnn/cnn_float_reference.hpp"
#include "cnn/cnn_int8_reference.hpp"

namespace gpsplace::cnn {

Int8ActionError int8_action_error(const CnnFloatWeights& weights, const CnnInt8Model& model,
                                  const ObservationNormalisation& normalisation, const uint8_t* images,
                                  const float* joint_info, size_t count) {
  Int8ActionError e;
  const CnnArchitecture& a = model.architecture;
  const size_t image_bytes = a.image_bytes();
  const TensorQuantisation points_q = model.tensors[kCnnQuantFeaturePoints];
  const TensorQuantisation concat_q = model.tensors[kCnnQuantConcat];
  const TensorQuantisation fc2_q = model.tensors[kCnnQuantFc2Out];
  double action_sq = 0.0, float_sq = 0.0, points_sq = 0.0, concat_sq = 0.0, fc2_sq = 0.0, fc2_float_sq = 0.0;
  size_t action_n = 0, points_n = 0, concat_n = 0, fc2_n = 0;
  for (size_t i = 0; i < count; ++i) {
    const CnnFloatActivations f =
        cnn_float_reference(weights, normalisation, images + i * image_bytes, joint_info + i * a.joint_dim);
    const CnnInt8Activations q =
        cnn_int8_reference(model, normalisation, images + i * image_bytes, joint_info + i * a.joint_dim);
    for (size_t k = 0; k < f.action.size() && k < q.action.size(); ++k) {
      const double d = static_cast<double>(q.action[k]) - f.action[k];
      action_sq += d * d;
      float_sq += static_cast<double>(f.action[k]) * f.action[k];
      e.max_abs_rad = std::max(e.max_abs_rad, std::fabs(d));
      ++action_n;
    }
    for (size_t k = 0; k < f.feature_points.size() && k < q.feature_points.size(); ++k) {
      const double dequantised = static_cast<double>(points_q.scale) * (q.feature_points[k] - points_q.zero_point);
      const double d = dequantised - f.feature_points[k];
      points_sq += d * d;
      ++points_n;
    }
    // The float concat: FC1's output, else the feature points or the flattened map; then the joints.
    const std::vector<float>& image_part = a.fc1_outputs > 0 ? f.fc1 : (a.soft_argmax ? f.feature_points : f.features);
    for (size_t k = 0; k < q.concat.size(); ++k) {
      const float real = k < image_part.size() ? image_part[k] : f.joints.at(k - image_part.size());
      const double d = static_cast<double>(concat_q.scale) * (q.concat[k] - concat_q.zero_point) - real;
      concat_sq += d * d;
      ++concat_n;
    }
    for (size_t k = 0; k < f.fc2.size() && k < q.fc2.size(); ++k) {
      const double scale = model.fc2_channel_scale.empty() ? fc2_q.scale : model.fc2_channel_scale[k];
      const double d = scale * (q.fc2[k] - fc2_q.zero_point) - f.fc2[k];
      fc2_sq += d * d;
      fc2_float_sq += static_cast<double>(f.fc2[k]) * f.fc2[k];
      ++fc2_n;
    }
  }
  e.samples = count;
  if (action_n > 0) {
    e.rms_rad = std::sqrt(action_sq / static_cast<double>(action_n));
    e.float_rms_rad = std::sqrt(float_sq / static_cast<double>(action_n));
  }
  if (points_n > 0) e.feature_point_rms = std::sqrt(points_sq / static_cast<double>(points_n));
  if (concat_n > 0) e.concat_rms = std::sqrt(concat_sq / static_cast<double>(concat_n));
  if (fc2_n > 0) {
    e.fc2_rms = std::sqrt(fc2_sq / static_cast<double>(fc2_n));
    e.fc2_float_rms = std::sqrt(fc2_float_sq / static_cast<double>(fc2_n));
  }
  return e;
}

}  // namespace gpsplace::cnn
