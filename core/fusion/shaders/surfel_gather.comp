#version 460
// Copies the kept surfels (compacted, order-preserving index list) into the other map buffer,
// and records each one's new index at its old one (remap, filled with VKL_EMPTY_KEY before: the
// removed surfels keep that).
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
layout(binding = 0) uniform usamplerBuffer src;
layout(std430, binding = 1) writeonly buffer Dst { Surfel dst[]; };
layout(binding = 2) uniform usamplerBuffer indices;
layout(std430, binding = 3) readonly buffer Count { uint count[]; };  // [blocks]: total
layout(std430, binding = 4) writeonly buffer Remap { uint remap[]; };
layout(push_constant) uniform Push { CompactParams p; };

void main() {
  uint k = gl_GlobalInvocationID.x;
  if (k >= count[p.blocks]) return;
  uint i = texelFetch(indices, int(k)).x;
  dst[k] = fetchSurfel(src, i);
  remap[i] = k;
}
