#include "core/tsdf/integrate.h"

#include "core/tsdf/shaders.h"
#include "core/types/error.h"

namespace vklabel::tsdf {

using K = gpu::BindingKind;

namespace {

// A voxel is stored as one 64-bit word (layout.h).
const gpu::Context& withInt64(const gpu::Context& ctx) {
  VKL_CHECK(ctx.info().int64) << "TSDF integration needs a Vulkan device with shaderInt64; '" << ctx.info().name
                              << "' has not";
  return ctx;
}

}  // namespace

Integrator::Integrator(const gpu::Context& ctx, bool cropped)
    : integrate_(withInt64(ctx), {shaders::tsdf_integrate_comp,
                       {K::StorageBuffer, K::TexelFloat, K::TexelUint, K::StorageBuffer, K::StorageBuffer,
                        K::StorageBuffer, K::StorageBuffer, K::TexelUint},
                       sizeof(layout::FrameParams),
                       {{VKL_SPEC_WORKGROUP_X, blockThreads(ctx)},
                        {VKL_SPEC_TSDF_BLOCKS, blocksPerGroup(ctx)},
                        {VKL_SPEC_VARIANT, cropped ? VKL_TSDF_CROPPED : VKL_TSDF_UNCROPPED}}}) {}

void Integrator::record(VkCommandBuffer cmd, const DepthFrame& frame, const layout::FrameParams& p,
                        const TsdfVolume& v) const {
  integrate_.dispatchIndirect(cmd, {v.params(), frame.depth(), frame.color(), v.hash(), v.listed(), v.voxels(), v.counters(),
                               v.voxels()},
                              p,
                              v.counters().raw(), VKL_TSDF_INTEGRATE_ARGS * sizeof(uint32_t));
  gpu::computeBarrier(cmd);
}

}  // namespace vklabel::tsdf
