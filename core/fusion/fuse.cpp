#include "core/fusion/fuse.h"

#include <algorithm>
#include <cmath>

#include "core/fusion/layout.h"
#include "core/fusion/detail/pipeline_desc.h"
#include "core/fusion/shaders.h"

namespace vklabel::fusion {

namespace L = fusion::layout;
using gpu::divUp;
using K = gpu::BindingKind;

namespace {
// Pixels per invocation of fuse_associate.comp: a run shares its candidates' fetches on a CPU
// device; a GPU wants one pixel per thread.
uint32_t associateRun(const gpu::Context& ctx) { return ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 8u : 1u; }

gpu::ComputePipelineDesc associateDesc(const gpu::Context& ctx) {
  gpu::ComputePipelineDesc d = desc(shaders::fuse_associate_comp,
                                    {K::TexelUvec4, K::TexelUint, K::TexelFloat, K::TexelVec4, K::StorageBuffer,
                                     K::StorageBuffer, K::StorageBuffer},
                                    sizeof(L::FuseParams));
  d.spec_constants.push_back({VKL_SPEC_FUSE_RUN, associateRun(ctx)});
  return d;
}
}  // namespace

Fuser::Fuser(const gpu::Context& ctx, const FusionConfig& c, const Intrinsics& K)
    : ctx_(ctx),
      config_(c),
      K_(K),
      associate_(ctx, associateDesc(ctx)),
      update_(ctx, desc(shaders::fuse_update_comp,
                        {K::StorageBuffer, K::TexelFloat, K::TexelVec4, K::TexelUint, K::TexelUint, K::TexelUvec4,
                         K::TexelUint},
                        sizeof(L::FuseParams))),
      append_(ctx, desc(shaders::fuse_append_comp,
                        {K::StorageBuffer, K::TexelFloat, K::TexelVec4, K::TexelUint, K::TexelUint, K::StorageBuffer,
                         K::StorageBuffer},
                        sizeof(L::FuseParams))),
      cleanup_(ctx, desc(shaders::fuse_cleanup_comp, {K::TexelUvec4, K::TexelFloat, K::StorageBuffer, K::StorageBuffer},
                         sizeof(L::FuseParams))),
      gather_(ctx, desc(shaders::surfel_gather_comp,
                        {K::TexelUvec4, K::StorageBuffer, K::TexelUint, K::StorageBuffer, K::StorageBuffer},
                        sizeof(L::CompactParams))),
      compaction_(ctx),
      // A CPU device pays for every invocation, new pixel or not: a few workgroups stride over
      // the frame's new pixels (enough for lavapipe's threads to balance on a busy machine; with 4
      // one late thread held the dispatch up, docs/benchmarks.md). A GPU takes one invocation per
      // pixel.
      append_groups_(ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 32u
                                                                    : divUp(uint32_t(K.width) * uint32_t(K.height), 256)) {
  const size_t n = size_t(K.width) * K.height;
  claims_ = gpu::Buffer<uint32_t>(ctx, c.capacity);
  new_flags_ = gpu::Buffer<uint32_t>(ctx, n);
  chosen_ = gpu::Buffer<uint32_t>(ctx, n);
  // Counters the CPU reads every frame live in host-visible memory.
  new_sums_ = gpu::Buffer<uint32_t>(ctx, compaction_.blocks(uint32_t(n)) + 1, 0, gpu::Memory::HostVisible);
  new_pixels_ = gpu::Buffer<uint32_t>(ctx, n);
  keep_ = gpu::Buffer<uint32_t>(ctx, c.capacity);
  keep_sums_ = gpu::Buffer<uint32_t>(ctx, compaction_.blocks(c.capacity) + 1, 0, gpu::Memory::HostVisible);
  keep_indices_ = gpu::Buffer<uint32_t>(ctx, c.capacity);
}

FusionStats Fuser::run(const PreprocessedFrame& frame, const Eigen::Isometry3d& T_world_camera, uint32_t time,
                       const ModelPrediction& index, SurfelStore& surfels) const {
  ctx_.submitAndWait([&](VkCommandBuffer cmd) { recordFuse(cmd, frame, T_world_camera, time, index, surfels); },
                     "fuse");
  FusionStats stats = finishFuse(surfels);
  ctx_.submitAndWait([&](VkCommandBuffer cmd) { recordCleanup(cmd, frame, surfels); }, "cleanup");
  finishCleanup(surfels, stats);
  return stats;
}

void Fuser::recordFuse(VkCommandBuffer cmd, const PreprocessedFrame& frame, const Eigen::Isometry3d& T_world_camera,
                       uint32_t time, const ModelPrediction& index, const SurfelStore& surfels) const {
  VKL_CHECK(surfels.capacity <= config_.capacity)
      << "fusion: a map of " << surfels.capacity << " surfels for a fuser set up for " << config_.capacity;
  L::FuseParams& p = params_;
  p = {};
  fuse_finished_ = false;
  packTransform(T_world_camera, p.T_world_camera);
  p.fx = float(K_.fx), p.fy = float(K_.fy), p.cx = float(K_.cx), p.cy = float(K_.cy);
  p.width = uint32_t(K_.width), p.height = uint32_t(K_.height);
  p.surfels = surfels.count;
  p.time = time;
  p.depth_window = config_.fuse_depth_window_m;
  p.cos_angle = float(std::cos(config_.fuse_angle_threshold_deg * kDegToRad));
  p.conf_threshold = config_.confidence_threshold;
  p.unstable_window = config_.unstable_window;
  p.capacity = surfels.capacity;
  p.active_window = config_.active_window;
  p.max_depth = config_.depth_cutoff_m;
  const uint32_t npix = p.width * p.height;
  p.count_slot = compaction_.blocks(npix);
  // Association, update and the new-pixel compaction.
  claims_.recordFill(cmd, VKL_EMPTY_KEY, surfels.count);  // only claims of existing surfels are read
  gpu::computeBarrier(cmd);
  associate_.dispatch(cmd,
                      {surfels.map(), index.index_map, frame.raw_depth, frame.normal[0], claims_, new_flags_, chosen_},
                      p, divUp(p.width, 16 * associateRun(ctx_)), divUp(p.height, 16));
  gpu::computeBarrier(cmd);
  if (surfels.count)
    update_.dispatch(cmd,
                     {surfels.map(), frame.raw_depth, frame.normal[0], frame.color, claims_, surfels.map(), chosen_},
                     p, divUp(npix, 256));
  compaction_.record(cmd, new_flags_, npix, new_sums_, new_pixels_);
  append_.dispatch(cmd,
                   {surfels.map(), frame.raw_depth, frame.normal[0], frame.color, new_pixels_, new_sums_, chosen_},
                   p, append_groups_);
  gpu::computeBarrier(cmd);
}

FusionStats Fuser::finishFuse(SurfelStore& surfels) const {
  FusionStats stats;
  const uint32_t new_count = new_sums_.hostView()[params_.count_slot];
  const uint32_t room = surfels.capacity - surfels.count;
  stats.added = std::min(new_count, room);
  stats.map_full = new_count > room;
  surfels.count += stats.added;
  fuse_finished_ = true;
  return stats;
}

void Fuser::recordCleanup(VkCommandBuffer cmd, const PreprocessedFrame& frame, SurfelStore& surfels) const {
  // Cleanup: mark, compact stably into the spare buffer, swap. Over the map after append when
  // finishFuse has read its size, else over the largest size it can have reached (the shader
  // reads the real one and keeps nothing past it).
  const uint32_t npix = params_.width * params_.height;
  const uint32_t n = fuse_finished_ ? surfels.count
                                    : uint32_t(std::min<uint64_t>(surfels.capacity, uint64_t(params_.surfels) + npix));
  cleanup_slot_ = compaction_.blocks(n);
  const L::CompactParams cp{n, cleanup_slot_};
  cleanup_.dispatch(cmd, {surfels.map(), frame.raw_depth, keep_, new_sums_}, params_, divUp(std::max(n, 1u), 256));
  gpu::computeBarrier(cmd);
  compaction_.record(cmd, keep_, n, keep_sums_, keep_indices_);
  keep_.recordFill(cmd, VKL_EMPTY_KEY, n);  // the flags are spent: keep_ becomes the remap
  gpu::computeBarrier(cmd);
  gather_.dispatch(cmd, {surfels.map(), surfels.spare(), keep_indices_, keep_sums_, keep_}, cp,
                   divUp(std::max(n, 1u), 256));
  gpu::computeBarrier(cmd);
  surfels.current = 1 - surfels.current;
}

void Fuser::finishCleanup(SurfelStore& surfels, FusionStats& stats) const {
  VKL_CHECK(fuse_finished_) << "Fuser::finishCleanup before finishFuse: the map's size after append is not known";
  const uint32_t kept = keep_sums_.hostView()[cleanup_slot_];
  stats.removed = surfels.count - kept;
  surfels.count = kept;
}

}  // namespace vklabel::fusion
