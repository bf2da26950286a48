#version 460
// Pyramid of predicted model maps: level l+1 takes pixel (2x, 2y) of level l (ElasticFusion
// subsamples its model maps), the pixel the frame's pyramids centre their kernel on
// (pyramid.comp). Per Intrinsics::scaled() that pixel's ray is half a level-l pixel up-left of
// the level-(l+1) pixel's; the vertex moves along the surface, which point-to-plane ICP does not
// see (core/fusion/reference/fusion_reference.h: mapSubsampleReference).
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"

layout(local_size_x = 16, local_size_y = 16) in;
layout(binding = 0) uniform samplerBuffer vin;
layout(binding = 1) uniform samplerBuffer nin;
layout(std430, binding = 2) writeonly buffer OutVertex { vec4 vout[]; };
layout(std430, binding = 3) writeonly buffer OutNormal { vec4 nout[]; };
layout(push_constant) uniform Push { PyramidParams p; };

void main() {
  uvec2 px = gl_GlobalInvocationID.xy;
  if (px.x >= p.out_width || px.y >= p.out_height) return;
  uint src = (2u * px.y) * p.in_width + 2u * px.x;
  vout[px.y * p.out_width + px.x] = texelFetch(vin, int(src));
  nout[px.y * p.out_width + px.x] = texelFetch(nin, int(src));
}
