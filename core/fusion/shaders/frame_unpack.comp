#version 460
// A decoded frame as the CPU staged it (depth in metres, RGB8 as 3 bytes a pixel) to the raw
// depth fusion reads (depth cutoff applied), the packed colour and the count of pixels with
// depth, so the CPU only copies the decoder's output once into mapped memory.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "core/fusion/layout.h"

layout(local_size_x = 64) in;
layout(binding = 0) uniform samplerBuffer staged_depth;  // float per pixel
layout(binding = 1) uniform usamplerBuffer staged_rgb;   // RGB8 bytes, little-endian words
layout(std430, binding = 2) writeonly buffer RawDepth { float raw_depth[]; };
layout(std430, binding = 3) writeonly buffer Color { uint color[]; };
layout(std430, binding = 4) buffer Valid { uint valid_pixels; };
layout(push_constant) uniform Push { FrameUnpackParams p; };

uint rgbByte(uint b) { return (texelFetch(staged_rgb, int(b >> 2)).x >> (8u * (b & 3u))) & 0xffu; }

void main() {
  uint first = gl_GlobalInvocationID.x * p.run;
  uint end = min(first + p.run, p.pixels);
  uint valid = 0u;
  for (uint i = first; i < end; ++i) {
    float d = texelFetch(staged_depth, int(i)).x;
    if (isnan(d) || !(d > 0.0) || d > p.max_depth) d = 0.0;
    raw_depth[i] = d;
    valid += d > 0.0 ? 1u : 0u;
    uint c = 0u;
    if (p.has_color != 0u) {
      uint b = 3u * i;
      c = rgbByte(b) | (rgbByte(b + 1u) << 8) | (rgbByte(b + 2u) << 16);
    }
    color[i] = c;
  }
  valid = subgroupAdd(valid);
  if (subgroupElect() && valid != 0u) atomicAdd(valid_pixels, valid);
}
