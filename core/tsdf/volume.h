#pragma once
// The sparse TSDF volume on the device (data, no algorithm): a pool of voxel blocks, the hash
// table from block coordinates to pool index (Niessner et al. 2013), the pool's block keys, the
// per-frame list of touched blocks and the counters. Stages (BlockAllocator, Integrator,
// MeshExtractor) read and write it.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <tuple>
#include <vector>

#include "core/gpu/buffer.h"
#include "core/tsdf/layout.h"
#include "core/tsdf/tsdf_config.h"

namespace vklabel::tsdf {

// A block's coordinates in block sides (its first voxel is at coords * 8 * voxel_m).
using BlockCoords = Eigen::Vector3i;
struct BlockLess {
  bool operator()(const BlockCoords& a, const BlockCoords& b) const {
    return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
  }
};
// The volume as the CPU sees it (readback, and the CPU reference): voxels of each block,
// index x + 8 (y + 8 z).
using BlockVoxels = std::map<BlockCoords, std::vector<layout::Voxel>, BlockLess>;

// Key packing of layout.h (the shaders' blockKey/blockOfKey); VKL_TSDF_EMPTY outside the range.
uint32_t blockKey(const BlockCoords& b);
BlockCoords blockOfKey(uint32_t key);

struct VolumeCounts {
  uint32_t blocks = 0;          // allocated (at most the pool's capacity)
  uint32_t blocks_wanted = 0;   // asked for: more than `blocks` when the pool is full
  uint32_t hash_full = 0;       // insertions that found no slot
  uint32_t out_of_range = 0;    // band samples outside the key range
  uint32_t listed_dropped = 0;  // touched blocks the frame list had no room for
};

class TsdfVolume {
 public:
  TsdfVolume(const gpu::Context& ctx, const TsdfConfig& config);  // validates config
  const TsdfConfig& config() const { return config_; }
  uint32_t capacity() const { return config_.max_blocks; }
  uint32_t slots() const { return slots_; }

  // Device buffers, for the stages.
  const gpu::Buffer<layout::VolumeParams>& params() const { return params_; }
  const gpu::Buffer<layout::HashSlot>& hash() const { return hash_; }
  const gpu::Buffer<layout::Voxel>& voxels() const { return voxels_; }
  const gpu::Buffer<uint32_t>& blockKeys() const { return block_keys_; }
  const gpu::Buffer<uint32_t>& listed() const { return listed_; }  // the frame's touched slots
  const gpu::Buffer<uint32_t>& counters() const { return counters_; }  // VKL_TSDF_* (host-visible)

  // The counters as of the last completed submission.
  VolumeCounts counts() const;
  size_t deviceBytes() const { return volumeBytes(config_); }
  // Every allocated block's voxels (tests, debugging): a full readback.
  BlockVoxels download() const;

 private:
  TsdfConfig config_;
  uint32_t slots_ = 0;
  gpu::Buffer<layout::VolumeParams> params_;
  gpu::Buffer<layout::HashSlot> hash_;
  gpu::Buffer<layout::Voxel> voxels_;
  gpu::Buffer<uint32_t> block_keys_, listed_, counters_;
};

// Invocations of a per-block workgroup of integration: a voxel each on a GPU (512); on a CPU
// device one SIMD-wide group (8) that loops over the block's voxels, as each invocation has a
// fixed cost there (lavapipe; docs/benchmarks.md, "Scene meshes").
uint32_t blockThreads(const gpu::Context& ctx);
// Invocations of a per-block workgroup of marching cubes, which walks a block by rows of 8 voxels
// (mc_rows.comp): a row each on a GPU (64), one SIMD-wide group (8) on a CPU device.
uint32_t rowThreads(const gpu::Context& ctx);
// Blocks per workgroup of the per-block kernels (VKL_SPEC_TSDF_BLOCKS): one on a GPU; 8 on a CPU
// device, where each workgroup also has a fixed cost.
uint32_t blocksPerGroup(const gpu::Context& ctx);

// The VolumeParams the shaders read for `config`.
layout::VolumeParams volumeParams(const TsdfConfig& config, uint32_t slots);

}  // namespace vklabel::tsdf
