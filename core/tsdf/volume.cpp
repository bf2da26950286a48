#include "core/tsdf/volume.h"

#include <cstring>

#include "core/tsdf/voxel_codec.h"
#include "core/types/error.h"

namespace vklabel::tsdf {

namespace L = layout;

uint32_t blockKey(const BlockCoords& b) {
  const Eigen::Vector3i k = b.array() + VKL_TSDF_KEY_BIAS;
  if ((k.array() < 0).any() || (k.array() >= (1 << VKL_TSDF_KEY_BITS)).any()) return VKL_TSDF_EMPTY;
  return (uint32_t(k.x()) << (2 * VKL_TSDF_KEY_BITS)) | (uint32_t(k.y()) << VKL_TSDF_KEY_BITS) | uint32_t(k.z());
}

BlockCoords blockOfKey(uint32_t key) {
  const uint32_t m = (1u << VKL_TSDF_KEY_BITS) - 1;
  return BlockCoords(int(key >> (2 * VKL_TSDF_KEY_BITS)), int((key >> VKL_TSDF_KEY_BITS) & m), int(key & m)).array() -
         VKL_TSDF_KEY_BIAS;
}

L::VolumeParams volumeParams(const TsdfConfig& c, uint32_t slots) {
  L::VolumeParams p{};
  if (c.crop) {
    const Eigen::Matrix<float, 3, 4> M = c.crop->T_box_world.matrix().topRows<3>().cast<float>();
    std::memcpy(p.T_box_world, M.data(), sizeof(p.T_box_world));
    for (int i = 0; i < 3; ++i) p.box_min[i] = float(c.crop->min_m[i]), p.box_max[i] = float(c.crop->max_m[i]);
    p.crop = 1;
  }
  p.voxel_m = float(c.voxel_m);
  p.truncation_m = float(c.truncation());
  p.min_depth_m = float(c.min_depth_m);
  p.max_depth_m = float(c.max_depth_m);
  p.max_weight = c.max_weight;
  p.hash_mask = slots - 1;
  p.capacity = c.max_blocks;
  p.min_weight = c.min_weight;
  p.noise_a_m = float(c.noise_a_m);
  p.noise_b_per_m = float(c.noise_b_per_m);
  p.noise_z0_m = float(c.noise_z0_m);
  p.weight_sigma_m = c.weight_reference_m > 0 ? float(c.depthSigma(c.weight_reference_m)) : 0.0f;
  p.truncation_sigmas = float(c.truncation_sigmas);
  p.min_noise_weight = float(c.minNoiseWeight());
  p.max_sample_depth_m = float(c.sampleDepthLimit());
  p.dropoff_m = c.weight_dropoff ? float(c.voxel_m) : 0.0f;
  const VoxelCodec codec(c);
  p.tsdf_per_step = codec.tsdf_per_step;
  p.steps_per_tsdf = codec.steps_per_tsdf;
  p.weight_per_step = codec.weight_per_step;
  p.steps_per_weight = codec.steps_per_weight;
  return p;
}

uint32_t blockThreads(const gpu::Context& ctx) {
  return ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 8u : VKL_TSDF_BLOCK_VOXELS;
}
uint32_t rowThreads(const gpu::Context& ctx) {
  return ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 8u : VKL_TSDF_BLOCK_ROWS;
}
uint32_t blocksPerGroup(const gpu::Context& ctx) { return ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 8u : 1u; }

TsdfVolume::TsdfVolume(const gpu::Context& ctx, const TsdfConfig& config) : config_(config) {
  validate(config);
  // The stages read the pool (two uints a voxel) and marching cubes its edge indices (three)
  // through texel views.
  const uint64_t texels_per_block = 3ull * VKL_TSDF_BLOCK_VOXELS;
  const uint64_t most_blocks = ctx.limits().maxTexelBufferElements / texels_per_block;
  VKL_CHECK(config.max_blocks <= most_blocks)
      << "--max-blocks " << config.max_blocks << ": device '" << ctx.info().name << "' holds at most " << most_blocks
      << " blocks (its texel views reach " << ctx.limits().maxTexelBufferElements
      << " elements); lower --max-blocks, or raise --voxel or narrow --bounds for fewer blocks";
  slots_ = hashSlots(config);
  params_ = gpu::Buffer<L::VolumeParams>(ctx, 1);
  const L::VolumeParams p = volumeParams(config, slots_);
  params_.upload(std::span<const L::VolumeParams>(&p, 1));
  hash_ = gpu::Buffer<L::HashSlot>(ctx, slots_);
  voxels_ = gpu::Buffer<L::Voxel>(ctx, size_t(config.max_blocks) * VKL_TSDF_BLOCK_VOXELS);
  block_keys_ = gpu::Buffer<uint32_t>(ctx, config.max_blocks);
  listed_ = gpu::Buffer<uint32_t>(ctx, config.max_blocks);
  counters_ = gpu::Buffer<uint32_t>(ctx, VKL_TSDF_COUNTERS, VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT, gpu::Memory::HostVisible);
  ctx.submitAndWait([&](VkCommandBuffer cmd) {
    hash_.recordFill(cmd, VKL_TSDF_EMPTY);  // empty keys, unassigned blocks, touched by no frame
    voxels_.recordFill(cmd, 0);             // weight 0: unobserved
    counters_.recordFill(cmd, 0);
    gpu::computeBarrier(cmd);
  });
}

VolumeCounts TsdfVolume::counts() const {
  const auto c = counters_.hostView();
  VolumeCounts r;
  r.blocks_wanted = c[VKL_TSDF_BLOCKS];
  r.blocks = std::min(r.blocks_wanted, config_.max_blocks);
  r.hash_full = c[VKL_TSDF_HASH_FULL];
  r.out_of_range = c[VKL_TSDF_OUT_OF_RANGE];
  r.listed_dropped = c[VKL_TSDF_VISIBLE_DROPPED];
  return r;
}

BlockVoxels TsdfVolume::download() const {
  const uint32_t n = counts().blocks;
  BlockVoxels out;
  if (n == 0) return out;
  const auto keys = block_keys_.download(n);
  const auto voxels = voxels_.download(size_t(n) * VKL_TSDF_BLOCK_VOXELS);
  for (uint32_t b = 0; b < n; ++b)
    out[blockOfKey(keys[b])].assign(voxels.begin() + size_t(b) * VKL_TSDF_BLOCK_VOXELS,
                                    voxels.begin() + size_t(b + 1) * VKL_TSDF_BLOCK_VOXELS);
  return out;
}

}  // namespace vklabel::tsdf
