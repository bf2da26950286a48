#version 460
// Marching cubes, first pass: each row of 8 voxels along x (row = y + 8 z of its block) as one
// word, bit x set in the low byte where the voxel is observed (observedVoxel) and in the second
// byte where it is observed with a negative distance (McRows in layout.h). mc_vertices.comp and
// mc_triangles.comp find the sign changes and the complete cubes of a whole row by bit
// operations on these words, so they read voxels only where a vertex lies.
#extension GL_GOOGLE_include_directive : require
#include "core/tsdf/layout.h"
#include "tsdf_common.glsl"

// A workgroup takes BLOCKS blocks, an invocation a row at a time (tsdf::rowThreads): the 64 rows
// of a block over 64 invocations on a GPU, over one SIMD-wide group on a CPU device.
layout(local_size_x_id = VKL_SPEC_WORKGROUP_X) in;
layout(constant_id = VKL_SPEC_TSDF_BLOCKS) const uint BLOCKS = 1u;
layout(std430, binding = 0) readonly buffer Volume { VolumeParams vol; };
layout(binding = 1) uniform usamplerBuffer voxels;  // the pool as texels (fetchVoxel)
layout(std430, binding = 2) writeonly buffer Rows { uint rows[]; };
layout(push_constant) uniform Push { ExtractParams p; };

void main() {
  uint b0 = BLOCKS * (gl_WorkGroupID.x + VKL_TSDF_GROUPS_X * gl_WorkGroupID.y);
  // The thresholds read once: on CPU devices each storage-buffer load is a loop over the SIMD
  // lanes (tsdf_integrate.comp).
  float min_frames = vol.min_weight, min_noise_weight = vol.min_noise_weight;
  VoxelCodec codec = codecOf(vol);
  for (uint b = b0; b < min(b0 + BLOCKS, p.blocks); ++b) {
    for (uint r = gl_LocalInvocationIndex; r < VKL_TSDF_BLOCK_ROWS; r += gl_WorkGroupSize.x) {
      uint word = 0u;
      for (uint x = 0u; x < VKL_TSDF_BLOCK_SIDE; ++x) {
        VoxelValue v = fetchVoxel(voxels, b * VKL_TSDF_BLOCK_VOXELS + r * VKL_TSDF_BLOCK_SIDE + x, codec);
        uint bits = v.tsdf < 0.0 ? 1u | (1u << VKL_TSDF_ROW_NEGATIVE_SHIFT) : 1u;
        if (observedVoxel(v, min_frames, min_noise_weight)) word |= bits << x;
      }
      rows[b * VKL_TSDF_BLOCK_ROWS + r] = word;
    }
  }
}
