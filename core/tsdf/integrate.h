#pragma once
// Stage 2 of integration: every voxel of the frame's listed blocks takes the frame's projective
// truncated distance and colour into its running average (tsdf_integrate.comp, sized by
// BlockAllocator).
#include <vulkan/vulkan.h>

#include "core/gpu/pipeline.h"
#include "core/tsdf/depth_frame.h"
#include "core/tsdf/volume.h"

namespace vklabel::tsdf {

class Integrator {
 public:
  // `cropped`: the volume has a crop box (TsdfConfig::crop).
  Integrator(const gpu::Context& ctx, bool cropped);
  // Records into `cmd`, after BlockAllocator::record: in: frame at params' pose, the volume's
  // block list; out: the listed blocks' voxels.
  void record(VkCommandBuffer cmd, const DepthFrame& frame, const layout::FrameParams& params,
              const TsdfVolume& volume) const;

 private:
  gpu::ComputePipeline integrate_;
};

}  // namespace vklabel::tsdf
