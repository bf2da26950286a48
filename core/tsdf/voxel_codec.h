#pragma once
// The 8-byte voxel (layout::Voxel) on the host: its 16-bit distance and weight scales, and
// packing as tsdf_common.glsl's packVoxel / unpackVoxel do it, for readback and the CPU reference.
#include <cstdint>

#include "core/tsdf/layout.h"
#include "core/tsdf/tsdf_config.h"

namespace vklabel::tsdf {

struct VoxelValue {
  float tsdf = 0.0f;    // in units of the truncation
  float weight = 0.0f;  // 0: unobserved
  uint32_t color = 0;   // RGB8, frame count in the top byte
};

struct VoxelCodec {
  // The distance spans the widest truncation a sample can have (TsdfConfig::truncation_sigmas),
  // the weight up to max_weight.
  explicit VoxelCodec(const TsdfConfig& c);
  float tsdf_per_step, steps_per_tsdf, weight_per_step, steps_per_weight;

  VoxelValue unpack(const layout::Voxel& v) const;
  layout::Voxel pack(const VoxelValue& v) const;
};

}  // namespace vklabel::tsdf
