#version 460
// Model prediction, splat passes over active (or inactive, or all) surfels (ElasticFusion Sec. 4.1 renders the
// surfel map as discs; we splat in compute). Each surfel is a disc in its tangent plane: a
// pixel in the square of half-size min(ceil(radius * f / z), max_splat_px) around the
// projection is covered where its ray meets the plane within the radius, at that ray depth
// (as ElasticFusion's splat fragment shader), so slanted surfaces are not biased towards the
// camera.
//  VARIANT 0: nearest depth per pixel (atomicMin on the float bits).
//  VARIANT 1: among surfels within depth_tolerance (relative) of that minimum, the one whose
//  centre projects nearest the pixel, then the smallest index: key = distance (1/16 px, 6 bits)
//  above the index (predict_gather.comp decodes it). Without the distance, coplanar surfels tie
//  and the lowest index (the up-left neighbour, by creation order) wins: colour and fusion
//  association would be biased by a pixel.
#extension GL_GOOGLE_include_directive : require
#include "host_device.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
layout(constant_id = VKL_SPEC_VARIANT) const uint PASS = 0;
layout(binding = 0) uniform usamplerBuffer surfels;  // Surfel[] read as texels (fetchSurfel)
layout(std430, binding = 1) buffer DepthKey { uint depth_key[]; };
layout(std430, binding = 2) buffer IndexMap { uint index_map[]; };
layout(binding = 3) uniform usamplerBuffer depth_key_in;  // pass 1: pass 0's keys, read as texels
layout(push_constant) uniform Push { PredictParams p; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= p.surfels) return;
  Surfel s = fetchSurfel(surfels, i);
  vec2 cr = unpackHalf2x16(s.conf_radius);
  bool is_active = p.time - s.last_seen <= p.active_window;
  if (cr.x < p.min_conf || (p.surfel_filter == VKL_PREDICT_ACTIVE && !is_active) || (p.surfel_filter == VKL_PREDICT_INACTIVE && is_active))
    return;
  vec3 c = transformPoint(p.T_camera_world, vec3(s.x, s.y, s.z));
  if (c.z <= 0.05) return;
  float u = p.fx * c.x / c.z + p.cx, v = p.fy * c.y / c.z + p.cy;
  int half_px = int(min(ceil(cr.y * p.fx / c.z), p.max_splat_px));
  int u0 = int(round(u)), v0 = int(round(v));
  vec3 n = rotateVector(p.T_camera_world, decodeNormal(s.normal));
  float nc = dot(n, c);
  float rad = max(cr.y, 0.5 * c.z / p.fx);
  // Only the pixels whose rays can meet the disc: covered points lie within rad of c, so they
  // project within f rad |(c_x, c_z)| / (c_z (c_z - rad)) of u (Cauchy-Schwarz on the
  // projection's numerator), likewise in v; about 3 a side instead of the square's 5. The same
  // pixels as the whole square (fusion_reference.cpp walks the square), 1.6x faster on lavapipe.
  int du0 = -half_px, du1 = half_px, dv0 = -half_px, dv1 = half_px;
  if (c.z > 2.0 * rad) {
    float k = rad / (c.z * (c.z - rad));
    float ru = p.fx * k * length(c.xz) + 0.01, rv = p.fy * k * length(c.yz) + 0.01;
    du0 = max(du0, int(ceil(u - ru)) - u0);
    du1 = min(du1, int(floor(u + ru)) - u0);
    dv0 = max(dv0, int(ceil(v - rv)) - v0);
    dv1 = min(dv1, int(floor(v + rv)) - v0);
  }
  for (int dv = dv0; dv <= dv1; ++dv)
    for (int du = du0; du <= du1; ++du) {
      int uu = u0 + du, vv = v0 + dv;
      if (uu < 0 || vv < 0 || uu >= int(p.width) || vv >= int(p.height)) continue;
      vec3 ray = vec3((float(uu) - p.cx) / p.fx, (float(vv) - p.cy) / p.fy, 1.0);
      float nd = dot(n, ray);
      if (abs(nd) < 1e-3) continue;
      float t = nc / nd;  // ray depth (ray.z = 1) where it meets the disc plane
      if (t <= 0.05 || distance(t * ray, c) > rad) continue;
      uint key = floatBitsToUint(t);
      uint pix = uint(vv) * p.width + uint(uu);
      if (PASS == 0) {
        atomicMin(depth_key[pix], key);
      } else if (t <= uintBitsToFloat(texelFetch(depth_key_in, int(pix)).x) * (1.0 + p.depth_tolerance)) {
        uint dq = min(uint(distance(vec2(u, v), vec2(uu, vv)) * 16.0), (1u << (32 - VKL_SPLAT_INDEX_BITS)) - 2u);
        atomicMin(index_map[pix], (dq << VKL_SPLAT_INDEX_BITS) | i);
      }
    }
}
