#pragma once
// Fusion (ElasticFusion's GlobalModel update): a tracked frame merged into the surfel map.
#include <Eigen/Geometry>

#include "core/fusion/fusion_config.h"
#include "core/fusion/layout.h"
#include "core/fusion/maps.h"
#include "core/gpu/pipeline.h"
#include "core/kernels/reduction.h"

namespace vklabel::fusion {

struct FusionStats {
  uint32_t added = 0, removed = 0;
  bool map_full = false;
};

class Fuser {
 public:
  Fuser(const gpu::Context& ctx, const FusionConfig& config, const Intrinsics& K);
  // Frame at its tracked pose into the map; `index` is a prediction at that pose (all active
  // surfels). Updates surfels in place, appends new ones, removes unstable/violating ones.
  FusionStats run(const PreprocessedFrame& frame, const Eigen::Isometry3d& T_world_camera, uint32_t time,
                  const ModelPrediction& index, SurfelStore& surfels) const;
  // run() in its steps, for a caller that records more work into the same submissions
  // (FusionEngine): recordFuse() records association, update and append; once that has
  // completed, finishFuse() adds the new surfels to surfels.count. recordCleanup() records the
  // cleanup and makes the compacted buffer current (work recorded after it in the same
  // submission reads the map after cleanup): after finishFuse over the map's size, before it
  // (in the same submission as recordFuse) over the largest size the map can have reached.
  // Once all has completed: finishFuse(), then finishCleanup() sets surfels.count and the
  // removed count. One frame at a time.
  void recordFuse(VkCommandBuffer cmd, const PreprocessedFrame& frame, const Eigen::Isometry3d& T_world_camera,
                  uint32_t time, const ModelPrediction& index, const SurfelStore& surfels) const;
  FusionStats finishFuse(SurfelStore& surfels) const;
  void recordCleanup(VkCommandBuffer cmd, const PreprocessedFrame& frame, SurfelStore& surfels) const;
  void finishCleanup(SurfelStore& surfels, FusionStats& stats) const;
  // The last run's association, for the kernel parity tests: per surfel the claiming pixel
  // (VKL_EMPTY_KEY: none), per pixel 1 = new surfel. (After run, surfels.spare() still holds
  // the map as it was before cleanup: updated surfels, then the appended ones.)
  const gpu::Buffer<uint32_t>& claims() const { return claims_; }
  const gpu::Buffer<uint32_t>& newFlags() const { return new_flags_; }
  // Also for ModelPredictor::refresh: per pixel the surfel it chose or created (its index before
  // cleanup; VKL_EMPTY_KEY: none), and per surfel before cleanup its index after (VKL_EMPTY_KEY:
  // removed), the first surfels.count + added entries.
  const gpu::Buffer<uint32_t>& pixelSurfels() const { return chosen_; }
  const gpu::Buffer<uint32_t>& surfelRemap() const { return keep_; }

 private:
  const gpu::Context& ctx_;
  FusionConfig config_;
  Intrinsics K_;
  gpu::ComputePipeline associate_, update_, append_, cleanup_, gather_;
  kernels::StreamCompaction compaction_;
  uint32_t append_groups_;  // fuse_append's workgroups (its invocations stride over the new pixels)
  // keep_: cleanup's keep flags, then (once compacted) the remap.
  mutable gpu::Buffer<uint32_t> claims_, new_flags_, chosen_, new_sums_, new_pixels_, keep_, keep_sums_, keep_indices_;
  mutable fusion::layout::FuseParams params_{};  // the frame being fused (recordFuse)
  mutable bool fuse_finished_ = false;  // finishFuse ran since recordFuse
  mutable uint32_t cleanup_slot_ = 0;   // where keep_sums_ holds the kept count
};

}  // namespace vklabel::fusion
