#version 460
// Copies the kept surfels (compacted, order-preserving index list) into the other map buffer.
#extension GL_GOOGLE_include_directive : require
#include "host_device.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
layout(binding = 0) uniform usamplerBuffer src;
layout(std430, binding = 1) writeonly buffer Dst { Surfel dst[]; };
layout(binding = 2) uniform usamplerBuffer indices;
layout(std430, binding = 3) readonly buffer Count { uint count[]; };  // [blocks]: total
layout(push_constant) uniform Push { CompactParams p; };

void main() {
  uint k = gl_GlobalInvocationID.x;
  if (k >= count[p.blocks]) return;
  dst[k] = fetchSurfel(src, texelFetch(indices, int(k)).x);
}
