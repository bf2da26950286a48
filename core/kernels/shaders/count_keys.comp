#version 460
// Counts the entries of two key maps (index maps) that hold a key (!= VKL_EMPTY_KEY): out[0]
// for the first, out[1] for the second. One atomic per subgroup and map. CPU reference:
// kernels::countKeysReference.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_basic : require
#include "core/kernels/layout.h"

layout(local_size_x = 256) in;
layout(binding = 0) uniform usamplerBuffer keys_a;
layout(binding = 1) uniform usamplerBuffer keys_b;
layout(std430, binding = 2) buffer Counts { uint counts[]; };
layout(push_constant) uniform Push { ReduceParams p; };  // count = entries of each map

void main() {
  uint i = gl_GlobalInvocationID.x;
  bool in_range = i < p.count;
  uint a = subgroupAdd(in_range && texelFetch(keys_a, int(min(i, p.count - 1))).x != VKL_EMPTY_KEY ? 1u : 0u);
  uint b = subgroupAdd(in_range && texelFetch(keys_b, int(min(i, p.count - 1))).x != VKL_EMPTY_KEY ? 1u : 0u);
  if (subgroupElect()) {
    if (a > 0u) atomicAdd(counts[0], a);
    if (b > 0u) atomicAdd(counts[1], b);
  }
}
