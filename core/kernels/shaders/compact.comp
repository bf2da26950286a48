#version 460
// Stable (order-preserving) stream compaction: the indices i with flag[i] != 0, in increasing
// order, plus their count. Three passes over blocks of BLOCK elements
// (a classic scan-then-scatter, Blelloch 1990 / GPU Gems 3 ch. 39):
//   COUNT:   flags -> per-block totals
//   SCAN:    per-block totals -> exclusive block offsets (one workgroup, chunked), total at [blocks]
//   SCATTER: flags + block offsets -> out[offset + rank] = i
// Each thread owns PER_THREAD consecutive elements, so rank order equals index order.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_basic : require
#include "core/kernels/layout.h"

layout(local_size_x = VKL_COMPACT_THREADS) in;
layout(constant_id = VKL_SPEC_VARIANT) const uint PASS = VKL_COMPACT_COUNT;
layout(constant_id = VKL_SPEC_COMPACT_PER_THREAD) const uint PER_THREAD = 4;
const uint BLOCK = VKL_COMPACT_THREADS * PER_THREAD;
layout(binding = 0) uniform usamplerBuffer flags;
layout(std430, binding = 1) buffer BlockSums { uint block_sums[]; };  // blocks + 1
layout(std430, binding = 2) writeonly buffer Indices { uint indices[]; };
layout(push_constant) uniform Push { CompactParams p; };

shared uint subgroup_totals[64];

// Exclusive prefix sum of `value` over the workgroup; *total receives the workgroup sum.
uint workgroupExclusiveSum(uint value, out uint total) {
  uint inclusive = subgroupInclusiveAdd(value);
  if (gl_SubgroupInvocationID == gl_SubgroupSize - 1) subgroup_totals[gl_SubgroupID] = inclusive;
  barrier();
  uint before = 0;
  total = 0;
  for (uint s = 0; s < gl_NumSubgroups; ++s) {
    uint t = subgroup_totals[s];
    if (s < gl_SubgroupID) before += t;
    total += t;
  }
  barrier();  // subgroup_totals may be reused by the caller
  return before + inclusive - value;
}

uint flagCount(uint first) {
  uint n = 0;
  for (uint k = 0; k < PER_THREAD; ++k) {
    uint i = first + k;
    // Counted without a branch (lavapipe would mask the update); the fetch stays in range.
    uint flag = texelFetch(flags, int(min(i, max(p.count, 1u) - 1u))).x;
    n += i < p.count && flag != 0u ? 1u : 0u;
  }
  return n;
}

void main() {
  uint t = gl_LocalInvocationID.x;
  if (PASS == VKL_COMPACT_COUNT) {
    uint total;
    workgroupExclusiveSum(flagCount(gl_WorkGroupID.x * BLOCK + t * PER_THREAD), total);
    if (t == 0) block_sums[gl_WorkGroupID.x] = total;
  } else if (PASS == VKL_COMPACT_SCAN) {
    uint carry = 0;
    for (uint base = 0; base < p.blocks; base += VKL_COMPACT_THREADS) {
      uint b = base + t;
      uint v = b < p.blocks ? block_sums[b] : 0u;
      uint total;
      uint excl = workgroupExclusiveSum(v, total);
      if (b < p.blocks) block_sums[b] = carry + excl;
      carry += total;
    }
    if (t == 0) block_sums[p.blocks] = carry;
  } else {
    uint first = gl_WorkGroupID.x * BLOCK + t * PER_THREAD;
    uint total;
    uint rank = block_sums[gl_WorkGroupID.x] + workgroupExclusiveSum(flagCount(first), total);
    for (uint k = 0; k < PER_THREAD; ++k) {
      uint i = first + k;
      if (i < p.count && texelFetch(flags, int(i)).x != 0u) indices[rank++] = i;
    }
  }
}
