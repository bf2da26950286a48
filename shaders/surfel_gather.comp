#version 460
// Copies the kept surfels (compacted, order-preserving index list) into the other map buffer.
#extension GL_GOOGLE_include_directive : require
#include "host_device.h"

layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Src { Surfel src[]; };
layout(std430, binding = 1) writeonly buffer Dst { Surfel dst[]; };
layout(std430, binding = 2) readonly buffer Indices { uint indices[]; };
layout(std430, binding = 3) readonly buffer Count { uint count[]; };  // [blocks]: total
layout(push_constant) uniform Push { CompactParams p; };

void main() {
  uint k = gl_GlobalInvocationID.x;
  if (k >= count[p.blocks]) return;
  dst[k] = src[indices[k]];
}
