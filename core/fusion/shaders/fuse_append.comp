#version 460
// Surfel fusion, new surfels: the compacted (order-preserving) list of unexplained pixels is
// appended after the current map, up to the capacity. Each such pixel records its new surfel in
// pixel_surfels (where fuse_associate left none), for the refreshed prediction.
// The dispatch's invocations stride over the list (Fuser: a few workgroups on a CPU device, one
// invocation per pixel on a GPU): the list is known only on the device, and lavapipe runs every
// invocation's code whether or not it has a new pixel, so one per pixel there paid for a whole
// frame each time.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = 0) buffer Surfels { Surfel surfels[]; };
layout(binding = 1) uniform samplerBuffer raw_depth;  // metres, 0: none
layout(binding = 2) uniform samplerBuffer normals;
layout(binding = 3) uniform usamplerBuffer colors;
layout(binding = 4) uniform usamplerBuffer new_pixels;
layout(std430, binding = 5) readonly buffer NewCount { uint new_count[]; };  // [blocks]: total
layout(std430, binding = 6) writeonly buffer PixelSurfels { uint pixel_surfels[]; };
layout(push_constant) uniform Push { FuseParams p; };

void appendSurfel(uint k) {
  uint pix = texelFetch(new_pixels, int(k)).x;
  vec3 v = rawVertex(texelFetch(raw_depth, int(pix)).x, pix, p.width, p.fx, p.fy, p.cx, p.cy).xyz;
  vec3 n = texelFetch(normals, int(pix)).xyz;
  float w = measurementWeight(pix, p.width, p.cx, p.cy), r = measurementRadius(v, n, p.fx);
  vec3 vw = transformPoint(p.T_world_camera, v);
  Surfel s;
  s.x = vw.x;
  s.y = vw.y;
  s.z = vw.z;
  s.conf_radius = packHalf2x16(vec2(w, r));
  s.normal = encodeNormal(rotateVector(p.T_world_camera, n));
  s.color = texelFetch(colors, int(pix)).x & 0x00ffffffu;
  s.init_time = p.time;
  s.last_seen = p.time;
  surfels[p.surfels + k] = s;
  pixel_surfels[pix] = p.surfels + k;
}

void main() {
  uint count = min(new_count[p.count_slot], p.capacity - min(p.surfels, p.capacity));
  uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint k = gl_GlobalInvocationID.x; k < count; k += stride) appendSurfel(k);
}
