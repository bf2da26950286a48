#pragma once
// Stage 1 of integration: the blocks a frame's truncation band meets are inserted into the
// volume's hash table, listed for this frame and given pool indices (tsdf_allocate.comp,
// tsdf_dispatch_args.comp, tsdf_assign.comp).
#include <vulkan/vulkan.h>

#include "core/gpu/pipeline.h"
#include "core/tsdf/depth_frame.h"
#include "core/tsdf/volume.h"

namespace vklabel::tsdf {

class BlockAllocator {
 public:
  explicit BlockAllocator(const gpu::Context& ctx);
  // Records into `cmd`: in: frame at params' pose; in/out: volume (hash, pool keys, the frame's
  // block list, counters with the dispatch sizes over the list). The list is ready for
  // Integrator::record after this.
  void record(VkCommandBuffer cmd, const DepthFrame& frame, const layout::FrameParams& params,
              const TsdfVolume& volume) const;

 private:
  gpu::ComputePipeline allocate_, args_, assign_;
};

}  // namespace vklabel::tsdf
