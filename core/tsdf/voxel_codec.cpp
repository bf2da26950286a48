#include "core/tsdf/voxel_codec.h"

#include <algorithm>
#include <cmath>

namespace vklabel::tsdf {

VoxelCodec::VoxelCodec(const TsdfConfig& c) {
  double mu = c.maxTruncation();
  mu = std::max(mu, c.truncation_sigmas * c.depthSigma(c.sampleDepthLimit()));  // samples reach past max_depth_m
  const double range = mu / c.truncation();
  tsdf_per_step = float(range / VKL_TSDF_DISTANCE_STEPS);
  steps_per_tsdf = float(VKL_TSDF_DISTANCE_STEPS / range);
  weight_per_step = float(double(c.max_weight) / VKL_TSDF_WEIGHT_STEPS);
  steps_per_weight = float(VKL_TSDF_WEIGHT_STEPS / double(c.max_weight));
}

// In float as on the device: one product per value, rounding half up.
VoxelValue VoxelCodec::unpack(const layout::Voxel& v) const {
  const auto distance = int16_t(uint16_t(v.distance_weight & 0xffffu));
  return {float(distance) * tsdf_per_step, float(v.distance_weight >> 16) * weight_per_step, v.color};
}

layout::Voxel VoxelCodec::pack(const VoxelValue& v) const {
  const float steps = float(VKL_TSDF_DISTANCE_STEPS);
  const float d = std::clamp(std::floor(v.tsdf * steps_per_tsdf + 0.5f), -steps, steps);
  const float w = std::clamp(std::floor(v.weight * steps_per_weight + 0.5f), 0.0f, float(VKL_TSDF_WEIGHT_STEPS));
  return {(uint32_t(int32_t(d)) & 0xffffu) | (uint32_t(w) << 16), v.color};
}

}  // namespace vklabel::tsdf
