#version 460
// Surfel fusion, update (ElasticFusion Sec. 4.2, Keller et al. Eq. 5): confidence-weighted
// running average of position, normal and colour with the claiming pixel's measurement, weighted
// by measurementWeight (fusion_common.glsl). A measurement much coarser than the surfel (radius >
// 1.5x) only adds confidence.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = 0) writeonly buffer Surfels { Surfel surfels[]; };
layout(binding = 5) uniform usamplerBuffer surfels_in;  // the same map read as texels (fetchSurfel)
layout(binding = 1) uniform samplerBuffer raw_depth;  // metres, 0: none
layout(binding = 2) uniform samplerBuffer normals;
layout(binding = 3) uniform usamplerBuffer colors;  // RGB8 per pixel
layout(binding = 4) uniform usamplerBuffer claims;   // per surfel: the pixel that updates it
layout(binding = 6) uniform usamplerBuffer chosen;   // per pixel: the surfel it chose (fuse_associate)
layout(push_constant) uniform Push { FuseParams p; };

// One invocation per pixel, not per surfel: the work stays that of a frame as the map grows.
// The pixel updates the surfel it chose if its claim won (claims[i] = the smallest pixel index).
void main() {
  uint pix = gl_GlobalInvocationID.x;
  if (pix >= p.width * p.height) return;
  uint i = texelFetch(chosen, int(pix)).x;
  if (i == VKL_EMPTY_KEY || texelFetch(claims, int(i)).x != pix) return;
  Surfel s = fetchSurfel(surfels_in, i);
  vec3 v = rawVertex(texelFetch(raw_depth, int(pix)).x, pix, p.width, p.fx, p.fy, p.cx, p.cy).xyz;
  vec3 n = texelFetch(normals, int(pix)).xyz;
  float w = measurementWeight(pix, p.width, p.cx, p.cy);
  float r = measurementRadius(v, n, p.fx);
  vec2 cr = unpackHalf2x16(s.conf_radius);
  float conf = cr.x, radius = cr.y;
  if (r <= 1.5 * radius) {
    vec3 vw = transformPoint(p.T_world_camera, v);
    vec3 nw = rotateVector(p.T_world_camera, n);
    float a = conf / (conf + w), b = w / (conf + w);
    vec3 pos = a * vec3(s.x, s.y, s.z) + b * vw;
    s.x = pos.x;
    s.y = pos.y;
    s.z = pos.z;
    s.normal = encodeNormal(normalize(a * decodeNormal(s.normal) + b * nw));
    vec4 c0 = unpackUnorm4x8(s.color), c1 = unpackUnorm4x8(texelFetch(colors, int(pix)).x);
    s.color = packUnorm4x8(vec4(a * c0.rgb + b * c1.rgb, 0.0));
    radius = min(radius, r);
  }
  s.conf_radius = packHalf2x16(vec2(min(conf + w, 60000.0), radius));
  s.last_seen = p.time;
  surfels[i] = s;
}
