#include "core/tsdf/allocate.h"

#include "core/tsdf/shaders.h"

namespace vklabel::tsdf {

using K = gpu::BindingKind;
using gpu::divUp;

BlockAllocator::BlockAllocator(const gpu::Context& ctx)
    : allocate_(ctx, {shaders::tsdf_allocate_comp,
                      {K::StorageBuffer, K::TexelFloat, K::StorageBuffer, K::StorageBuffer, K::StorageBuffer},
                      sizeof(layout::FrameParams)}),
      assign_(ctx, {shaders::tsdf_assign_comp,
                    {K::StorageBuffer, K::StorageBuffer, K::StorageBuffer, K::StorageBuffer, K::StorageBuffer}, 0}) {}

void BlockAllocator::record(VkCommandBuffer cmd, const DepthFrame& frame, const layout::FrameParams& p,
                            const TsdfVolume& v) const {
  v.counters().recordFill(cmd, 0, VKL_TSDF_VISIBLE + 1);  // the frame's list starts empty
  gpu::computeBarrier(cmd);
  allocate_.dispatch(cmd, {v.params(), frame.depth(), v.hash(), v.listed(), v.counters()}, p,
                     divUp(divUp(p.width, p.alloc_stride), 16), divUp(divUp(p.height, p.alloc_stride), 16));
  gpu::computeBarrier(cmd);
  // Over the whole list's room: threads past the frame's count return at once, which costs
  // less than sizing the dispatch on the device.
  assign_.dispatch(cmd, {v.params(), v.hash(), v.listed(), v.blockKeys(), v.counters()}, static_cast<const void*>(nullptr), 0,
                   divUp(v.capacity(), 64));
  gpu::computeBarrier(cmd);
}

}  // namespace vklabel::tsdf
