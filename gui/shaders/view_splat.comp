#version 460
// Surfel splats in compute (rasterising two triangles per surfel is set-up bound on CPU Vulkan):
// each surfel covers the pixels of its projected disc. One pass: a 64-bit atomicMin on
// (depth bits << 32 | surfel index) keeps the nearest surfel of every pixel, and of equal depths
// the smaller index, so the result does not depend on the order the threads run in (the float
// bits of a positive depth order like the floats). view_resolve.frag shades.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "view_common.glsl"

layout(local_size_x = 256) in;

layout(binding = 0) uniform usamplerBuffer surfels;  // ViewSurfel[] as texels: 3 per surfel
layout(std430, binding = 1) buffer Nearest { uint64_t nearest[]; };  // cleared to all ones
layout(push_constant) uniform Push { ViewMapParams p; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= p.surfel_count) return;
  // Only position and radius (the first texel): the rest is for the resolve pass.
  vec4 s = uintBitsToFloat(texelFetch(surfels, int(3u * i)));
  vec3 c = (toMat4(p.view.T_camera_world) * vec4(s.xyz, 1.0)).xyz;
  if (c.z <= p.view.near_m || c.z >= p.view.far_m) return;
  float u = p.view.fx * c.x / c.z + p.view.cx, v = p.view.fy * c.y / c.z + p.view.cy;
  // At least the centre pixel; at most max_radius_px (very near surfels leave gaps, not stalls).
  float r = min(s.w * p.view.fx / c.z, p.max_radius_px);
  if (u + r < -0.5 || v + r < -0.5 || u - r > p.view.width - 0.5 || v - r > p.view.height - 0.5) return;
  int w = int(p.view.width), h = int(p.view.height);
  int cu = int(round(u)), cv = int(round(v));
  uint64_t key = (uint64_t(floatBitsToUint(c.z)) << 32) | uint64_t(i);
  // The pixels at integer offsets (du, dv) from the centre pixel with du^2 + dv^2 <= r^2, row by
  // row: only the disc is visited, not its bounding square (at 1.4 px, 5 or 9 pixels of 25).
  float r2 = r * r;
  int rows = int(r);
  for (int dv = max(-rows, -cv); dv <= min(rows, h - 1 - cv); ++dv) {
    float left = r2 - float(dv * dv);
    int span = int(sqrt(left));
    if (float(span * span) > left) --span;  // sqrt rounded up
    if (float((span + 1) * (span + 1)) <= left) ++span;  // ... or down
    uint row = uint((cv + dv) * w);
    // No plain read to skip hidden pixels first: on lavapipe it costs as much as the atomic.
    for (int x = max(cu - span, 0); x <= min(cu + span, w - 1); ++x) atomicMin(nearest[row + uint(x)], key);
  }
}
