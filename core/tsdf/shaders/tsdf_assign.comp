#version 460
// Gives each newly listed block a pool index (blocks are never freed: the pool fills in order of
// first sight) and records its key there, for extraction and readback.
#extension GL_GOOGLE_include_directive : require
#include "core/tsdf/layout.h"

layout(local_size_x = VKL_TSDF_ASSIGN_THREADS) in;
layout(std430, binding = 0) readonly buffer Volume { VolumeParams vol; };
layout(std430, binding = 1) buffer Slots { HashSlot slots[]; };
layout(std430, binding = 2) readonly buffer Visible { uint visible[]; };
layout(std430, binding = 3) writeonly buffer Keys { uint block_keys[]; };
layout(std430, binding = 4) buffer Counters { uint counters[]; };

void main() {
  uint i = VKL_TSDF_ASSIGN_THREADS * (gl_WorkGroupID.x + VKL_TSDF_GROUPS_X * gl_WorkGroupID.y) + gl_LocalInvocationID.x;
  if (i >= min(counters[VKL_TSDF_VISIBLE], vol.capacity)) return;
  uint s = visible[i];
  if (slots[s].block != VKL_TSDF_EMPTY) return;
  uint b = atomicAdd(counters[VKL_TSDF_BLOCKS], 1u);
  if (b >= vol.capacity) return;  // the pool is full: the block stays unassigned (MeshStats::pool_full)
  slots[s].block = b;
  block_keys[b] = slots[s].key;
}
