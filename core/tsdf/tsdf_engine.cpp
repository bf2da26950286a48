#include "core/tsdf/tsdf_engine.h"

namespace vklabel::tsdf {

TsdfEngine::TsdfEngine(const gpu::Context& ctx, const Intrinsics& K, const TsdfConfig& config)
    : ctx_(ctx), volume_(ctx, config), frame_(ctx, K), allocator_(ctx), integrator_(ctx, config.crop.has_value()), extractor_(ctx) {}

void TsdfEngine::integrate(const Frame& frame, const Eigen::Isometry3d& T_world_camera) {
  frame_.upload(frame);
  const layout::FrameParams p = frame_.params(T_world_camera, frames_++, volume_.config());
  ctx_.submitAndWait([&](VkCommandBuffer cmd) {
    allocator_.record(cmd, frame_, p, volume_);
    integrator_.record(cmd, frame_, p, volume_);
  }, "tsdf integrate");
}

}  // namespace vklabel::tsdf
