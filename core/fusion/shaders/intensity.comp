#version 460
// Intensity image (float, [0, 1]) of a packed RGB8 colour image, for photometric tracking.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
layout(binding = 0) uniform usamplerBuffer color;
layout(std430, binding = 1) writeonly buffer Intensity { float intensity[]; };
layout(push_constant) uniform Push { ReduceParams p; };  // count = pixels

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < p.count) intensity[i] = luma(texelFetch(color, int(i)).x);
}
