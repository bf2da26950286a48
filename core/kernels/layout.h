// GPU layouts of core/kernels (bilateral filter, pyramid, normals, reductions, compaction),
// shared by C++ and GLSL.
#ifndef VKLABEL_KERNELS_LAYOUT_H
#define VKLABEL_KERNELS_LAYOUT_H

#include "shaders/common.h"

#ifdef __cplusplus
namespace vklabel::kernels::layout {
using uint = uint32_t;
#endif

#define VKL_SPEC_BILATERAL_RUN 3  // pixels per invocation of bilateral.comp (kernels::BilateralFilter)
#define VKL_SPEC_BILATERAL_RADIUS 4  // its window half-size: constant, so the window loops unroll
#define VKL_SPEC_BILATERAL_LATTICE 5  // kernels::BilateralConfig::lattice: 1, 2 or 4

// Per-pixel rows for the normal-equation reduction: J[6], residual, weight (0 = no data).
#define VKL_ROW_FLOATS 8
// Reduction output per group: 21 upper-triangular JtJ + 6 Jtr, then sum(w r^2) and count of the
// primary term (ICP), then the same two of the secondary term (photometric; 0 for plain rows).
#define VKL_REDUCE_VALUES 31
#define VKL_REDUCE_STRIDE 32
#define VKL_REDUCE_MAX_GROUPS 128  // partial systems of a reduction's first pass (kernels::reduceGroups)

// Stream compaction: a workgroup of VKL_COMPACT_THREADS threads handles a block of
// VKL_COMPACT_THREADS x (elements per thread, a specialisation constant: StreamCompaction).
#define VKL_COMPACT_THREADS 256
#define VKL_SPEC_COMPACT_PER_THREAD 3

// Pyramid variants (VKL_SPEC_VARIANT).
#define VKL_PYRAMID_DEPTH 0      // edge-aware: skips neighbours beyond 3 sigma of the centre depth
#define VKL_PYRAMID_INTENSITY 1  // plain 5x5 Gaussian

// Compaction passes (VKL_SPEC_VARIANT).
#define VKL_COMPACT_COUNT 0
#define VKL_COMPACT_SCAN 1
#define VKL_COMPACT_SCATTER 2

// An empty slot of a key buffer (count_keys.comp; fusion's splat keys).
#define VKL_EMPTY_KEY 0xffffffffu

VKL_STRUCT(BilateralParams) {
  uint width;
  uint height;
  float inv_2sigma_s2;   // 1 / (2 sigma_space^2), pixels^-2
  float inv_2sigma_d2;   // 1 / (2 sigma_depth^2), metres^-2
  float depth_min;       // metres; outside [min, max] -> 0 (invalid)
  float depth_max;
};

VKL_STRUCT(PyramidParams) {
  uint in_width;
  uint in_height;
  uint out_width;
  uint out_height;
  float max_depth_diff;  // metres (3 sigma_depth); depth variant only
};

VKL_STRUCT(VertexNormalParams) {
  uint width;
  uint height;
  float fx;
  float fy;
  float cx;
  float cy;
};

VKL_STRUCT(ReduceParams) {
  uint count;   // rows (pass 0) or partials (pass 1)
  uint groups;  // workgroups of pass 0
};

VKL_STRUCT(ImageParams) {
  uint width;
  uint height;
};

VKL_STRUCT(CompactParams) {
  uint count;   // elements
  uint blocks;  // ceil(count / block size)
};

#ifdef __cplusplus
static_assert(sizeof(BilateralParams) == 24);
static_assert(sizeof(PyramidParams) == 20);
static_assert(sizeof(VertexNormalParams) == 24);
static_assert(sizeof(ReduceParams) == 8);
static_assert(sizeof(ImageParams) == 8);
static_assert(sizeof(CompactParams) == 8);
}  // namespace vklabel::kernels::layout
#endif
#endif
