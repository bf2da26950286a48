#include "core/tsdf/allocate.h"

#include "core/tsdf/shaders.h"

namespace vklabel::tsdf {

using K = gpu::BindingKind;
using gpu::divUp;

BlockAllocator::BlockAllocator(const gpu::Context& ctx)
    : allocate_(ctx, {shaders::tsdf_allocate_comp,
                      {K::StorageBuffer, K::TexelFloat, K::StorageBuffer, K::StorageBuffer, K::StorageBuffer},
                      sizeof(layout::FrameParams)}),
      args_(ctx, {shaders::tsdf_dispatch_args_comp, {K::StorageBuffer, K::StorageBuffer}, 0,
                  {{VKL_SPEC_TSDF_BLOCKS, blocksPerGroup(ctx)}}}),
      assign_(ctx, {shaders::tsdf_assign_comp,
                    {K::StorageBuffer, K::StorageBuffer, K::StorageBuffer, K::StorageBuffer, K::StorageBuffer}, 0}) {}

void BlockAllocator::record(VkCommandBuffer cmd, const DepthFrame& frame, const layout::FrameParams& p,
                            const TsdfVolume& v) const {
  v.counters().recordFill(cmd, 0, VKL_TSDF_VISIBLE + 1);  // the frame's list starts empty
  gpu::computeBarrier(cmd);
  allocate_.dispatch(cmd, {v.params(), frame.depth(), v.hash(), v.listed(), v.counters()}, p,
                     divUp(divUp(p.width, p.alloc_stride), 16), divUp(divUp(p.height, p.alloc_stride), 16));
  gpu::computeBarrier(cmd);
  args_.dispatch(cmd, {v.params(), v.counters()}, static_cast<const void*>(nullptr), 0, 1);
  gpu::computeBarrier(cmd);
  assign_.dispatchIndirect(cmd, {v.params(), v.hash(), v.listed(), v.blockKeys(), v.counters()}, v.counters().raw(),
                           VKL_TSDF_ASSIGN_ARGS * sizeof(uint32_t));
  gpu::computeBarrier(cmd);
}

}  // namespace vklabel::tsdf
