// GPU layouts of core/tsdf (the sparse TSDF volume and marching cubes), shared by C++ and GLSL.
#ifndef VKLABEL_TSDF_LAYOUT_H
#define VKLABEL_TSDF_LAYOUT_H

#include "shaders/common.h"

#ifdef __cplusplus
namespace vklabel::tsdf::layout {
using uint = uint32_t;
#endif

// Voxel blocks of 8^3 voxels (InfiniTAM's SDF_BLOCK_SIZE, Open3D's default block resolution).
#define VKL_TSDF_BLOCK_SIDE 8u
#define VKL_TSDF_BLOCK_VOXELS 512u
// Marching cubes reads a block as 64 rows of 8 voxels along x (row y + 8 z), each row one word
// (mc_rows.comp): bit x of the low byte set where voxel x is observed, of the second byte where it
// is observed with a negative distance.
#define VKL_TSDF_BLOCK_ROWS 64u
#define VKL_TSDF_ROW_NEGATIVE_SHIFT 8u
// A block key packs the block coordinates, each biased by VKL_TSDF_KEY_BIAS into 10 bits:
// (x << 20) | (y << 10) | z. Blocks cover [-512, 511] block sides around the world origin
// (+-20 m at 5 mm voxels); VKL_TSDF_EMPTY has its two top bits set, so it is no key.
#define VKL_TSDF_KEY_BITS 10
#define VKL_TSDF_KEY_BIAS 512
#define VKL_TSDF_EMPTY 0xffffffffu

// One open-addressing hash slot (Niessner et al. 2013, voxel hashing, with linear probing):
// the block key, the block's index in the voxel pool (VKL_TSDF_EMPTY until assigned) and the
// last frame that touched it (so each frame lists a block once).
VKL_STRUCT(HashSlot) {
  uint key;
  uint block;
  uint frame;
  uint pad;
};

// Curless & Levoy 1996, in 8 bytes: the low half of `distance_weight` holds the truncated signed
// distance in units of the truncation (free space positive; beyond +-1 where the depth-dependent
// truncation is wider) as a signed 16-bit count of VolumeParams::tsdf_per_step, the high half its
// weight (the sum of the observations' inverse-variance weights) as an unsigned 16-bit count of
// weight_per_step; `color` the running mean colour as RGB8 with the number of frames that saw the
// voxel in the top byte (saturating at 255; the marching cubes threshold). Packed (packVoxel in
// tsdf_common.glsl, VoxelCodec on the host) as integration's store is one per voxel: on CPU devices
// each field stored at a per-invocation index is a loop over the SIMD lanes.
VKL_STRUCT(Voxel) {
  uint distance_weight;
  uint color;
};
#define VKL_TSDF_DISTANCE_STEPS 32767.0  // steps of the distance's magnitude
#define VKL_TSDF_WEIGHT_STEPS 65535.0
#define VKL_TSDF_COUNT_SHIFT 24u
#define VKL_TSDF_RGB_MASK 0xffffffu

// The grey (8-bit level) of surfaces integrated from a log without colour.
#define VKL_TSDF_NO_COLOR 180.0

// Set once per volume (a storage buffer): the grid, the crop box and the sensor range.
VKL_STRUCT(VolumeParams) {
  float T_box_world[12];  // world -> crop box frame, 3x4 column-major
  float box_min[4];       // crop box corners in its frame (xyz, w unused)
  float box_max[4];
  float voxel_m;
  float truncation_m;
  float min_depth_m;
  float max_depth_m;
  float max_weight;
  uint hash_mask;   // slots - 1 (a power of two)
  uint capacity;    // voxel blocks in the pool
  uint crop;        // 1: integrate only inside the box
  float min_weight; // marching cubes takes voxels seen in at least this many frames as observed
  // Depth noise sigma(z) = noise_a_m + noise_b_per_m (z - noise_z0_m)^2 (TsdfConfig).
  float noise_a_m;
  float noise_b_per_m;
  float noise_z0_m;
  float weight_sigma_m;      // sigma at the weight reference depth; 0: every observation weighs 1
  float truncation_sigmas;   // truncation at depth z: max(truncation_m, truncation_sigmas sigma(z))
  float min_noise_weight;    // marching cubes also needs this weight (TsdfConfig::max_sigma_m); 0: none
  float max_sample_depth_m;  // depth samples up to here update voxels up to max_depth_m (sampleDepthLimit)
  float dropoff_m;           // weight drop-off from here (or 3 sigma) behind the surface (TsdfConfig); 0: none
  // The voxel's 16-bit distance and weight (Voxel): the value of one step and the steps of one
  // unit, computed once on the host (VoxelCodec) so that the device and the CPU reference agree.
  float tsdf_per_step;
  float steps_per_tsdf;
  float weight_per_step;
  float steps_per_weight;
};

// Per frame (push constants).
VKL_STRUCT(FrameParams) {
  float T_world_camera[12];  // 3x4 column-major
  float fx;
  float fy;
  float cx;
  float cy;
  uint width;
  uint height;
  uint frame;  // integration counter, marks the blocks this frame lists
  uint has_color;
  uint alloc_stride;  // allocation walks the rays of every n-th pixel in x and y (allocationStride)
};

// Marching cubes output: a vertex in world metres with its RGB8 colour.
VKL_STRUCT(MeshVertex) {
  float x;
  float y;
  float z;
  uint color;
};

VKL_STRUCT(ExtractParams) {
  uint blocks;              // allocated blocks to walk
  uint vertex_capacity;
  uint triangle_capacity;
  uint max_triangles_case;  // triangles per cube case the table holds at most (McTable::kMaxTriangles)
};

// Counters (one host-visible buffer of uints, also the indirect dispatch arguments). A frame
// clears the first one, an extraction the first three.
#define VKL_TSDF_VISIBLE 0u          // blocks this frame listed
#define VKL_TSDF_VERTICES 1u         // marching cubes vertices asked for
#define VKL_TSDF_TRIANGLES 2u        // marching cubes triangles asked for
#define VKL_TSDF_BLOCKS 3u           // blocks asked for so far (past capacity: the pool is full)
#define VKL_TSDF_HASH_FULL 4u        // insertions that found no free slot
#define VKL_TSDF_VISIBLE_DROPPED 5u  // listed blocks beyond the list's size
#define VKL_TSDF_OUT_OF_RANGE 6u     // samples outside the key range (+-512 blocks)
#define VKL_TSDF_INTEGRATE_ARGS 7u   // 3 uints: tsdf_integrate's groups (one per VKL_SPEC_TSDF_BLOCKS listed blocks)
#define VKL_TSDF_ASSIGN_ARGS 10u     // 3 uints: tsdf_assign's groups (one per VKL_TSDF_ASSIGN_THREADS listed blocks)
#define VKL_TSDF_COUNTERS 13u
#define VKL_TSDF_ASSIGN_THREADS 64u

// Blocks per workgroup of tsdf_integrate.comp (listed blocks) and of the marching cubes kernels
// (tsdf::blocksPerGroup; their invocations per workgroup are VKL_SPEC_WORKGROUP_X).
#define VKL_SPEC_TSDF_BLOCKS 3

// Integration variants (VKL_SPEC_VARIANT): without a crop box the per-voxel test is compiled
// out, as CPU devices run every branch for every SIMD lane.
#define VKL_TSDF_UNCROPPED 0u
#define VKL_TSDF_CROPPED 1u

// Per-block dispatches are two-dimensional, VKL_TSDF_GROUPS_X workgroups per row (a dispatch
// has at most 65535 in x): block = group.x + VKL_TSDF_GROUPS_X * group.y.
#define VKL_TSDF_GROUPS_X 32768u

#ifdef __cplusplus
static_assert(sizeof(HashSlot) == 16);
static_assert(sizeof(Voxel) == 8);
static_assert(sizeof(VolumeParams) == 164);
static_assert(sizeof(FrameParams) == 84);
static_assert(sizeof(MeshVertex) == 16);
static_assert(sizeof(ExtractParams) == 16);
}  // namespace vklabel::tsdf::layout
#endif
#endif
