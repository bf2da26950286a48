#version 460
// Model prediction, one splat pass over active (or inactive, or all) surfels (ElasticFusion
// Sec. 4.1 renders the surfel map as discs; we splat in compute). Each surfel is a disc in its
// tangent plane: a pixel in the square of half-size min(ceil(radius * f / z), max_splat_px)
// around the projection is covered where its ray meets the plane within the radius, at that ray
// depth (as ElasticFusion's splat fragment shader), so slanted surfaces are not biased towards
// the camera.
// Per pixel one 64-bit atomicMin keeps the winner: key = ray depth with its float's low
// depth_drop_bits bits dropped (above; a relative bin of about splat_depth_tolerance), then the
// distance from the surfel's centre to the pixel (1/16 px, 6 bits), then the surfel index
// (predict_gather.comp decodes it). The nearest surface wins; within it, discs that tie in depth
// (coplanar surfels) compete by centre distance. Without the distance the lowest index (the
// up-left neighbour, by creation order) would win, and colour and fusion association would be
// biased by a pixel. One pass instead of a depth pass and an index pass: on lavapipe every
// scattered atomic costs about as much as the splat's arithmetic.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
layout(binding = 0) uniform usamplerBuffer surfels;  // Surfel[] read as texels (fetchSurfel)
layout(std430, binding = 1) buffer Keys { uint64_t keys[]; };
layout(binding = 2) uniform usamplerBuffer keys_seen;  // the same keys as 32-bit texels
layout(std430, binding = 3) buffer Cells { uint cell_bits[]; };  // mark_inactive: one bit per cell
layout(push_constant) uniform Push { PredictParams p; };

// Loop closure's coverage pre-test, in fusion's splat of the active model: an inactive surfel
// marks the cell of its centre pixel (u0, v0; clamped to the image) when its splat box, at most
// max_splat_px a side, meets the image. Every pixel an inactive prediction at this pose would
// cover then lies within max_splat_px of a marked cell, for a few atomics instead of a second
// splat over the whole map.
void markCell(int u0, int v0, int half_px) {
  if (u0 + half_px < 0 || v0 + half_px < 0 || u0 - half_px >= int(p.width) || v0 - half_px >= int(p.height)) return;
  uint cell = uint(clamp(v0, 0, int(p.height) - 1)) / VKL_COVERAGE_CELL_PX * p.cells_x +
              uint(clamp(u0, 0, int(p.width) - 1)) / VKL_COVERAGE_CELL_PX;
  uint bit = 1u << (cell & 31u);
  // Most cells hold many surfels: a plain read first skips the atomic once the bit is set.
  if ((cell_bits[cell >> 5] & bit) == 0u) atomicOr(cell_bits[cell >> 5], bit);
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= p.surfels) return;
  Surfel s = fetchSurfel(surfels, i);
  vec2 cr = unpackHalf2x16(s.conf_radius);
  bool is_active = p.time - s.last_seen <= p.active_window;
  bool mark = p.mark_inactive != 0u && !is_active;  // only marked, not splatted
  if (mark ? cr.x < p.mark_min_conf
           : (cr.x < p.min_conf || (p.surfel_filter == VKL_PREDICT_ACTIVE && !is_active) ||
              (p.surfel_filter == VKL_PREDICT_INACTIVE && is_active)))
    return;
  vec3 c = transformPoint(p.T_camera_world, vec3(s.x, s.y, s.z));
  if (c.z <= 0.05) return;
  float u = p.fx * c.x / c.z + p.cx, v = p.fy * c.y / c.z + p.cy;
  int half_px = int(min(ceil(cr.y * p.fx / c.z), p.max_splat_px));
  int u0 = int(round(u)), v0 = int(round(v));
  if (mark) {
    markCell(u0, v0, half_px);
    return;
  }
  vec3 n = rotateVector(p.T_camera_world, decodeNormal(s.normal));
  float nc = dot(n, c);
  float rad = max(cr.y, 0.5 * c.z / p.fx);
  // Only the pixels whose rays can meet the disc: covered points lie within rad of c, so they
  // project within f rad |(c_x, c_z)| / (c_z (c_z - rad)) of u (Cauchy-Schwarz on the
  // projection's numerator), likewise in v; about 3 a side instead of the square's 5. The same
  // pixels as the whole square (fusion_reference.cpp walks the square), at fewer iterations.
  int du0 = -half_px, du1 = half_px, dv0 = -half_px, dv1 = half_px;
  if (c.z > 2.0 * rad) {
    float k = rad / (c.z * (c.z - rad));
    float ru = p.fx * k * length(c.xz) + 0.01, rv = p.fy * k * length(c.yz) + 0.01;
    du0 = max(du0, int(ceil(u - ru)) - u0);
    du1 = min(du1, int(floor(u + ru)) - u0);
    dv0 = max(dv0, int(ceil(v - rv)) - v0);
    dv1 = min(dv1, int(floor(v + rv)) - v0);
  }
  // Clipped to the image: a surfel out of view (most of an inactive room) costs no iterations.
  du0 = max(du0, -u0);
  du1 = min(du1, int(p.width) - 1 - u0);
  dv0 = max(dv0, -v0);
  dv1 = min(dv1, int(p.height) - 1 - v0);
  // One loop over the box's pixels, row by row, rather than two nested loops: lavapipe masks
  // every loop level per lane, so one level is faster.
  int count = max(du1 - du0 + 1, 0) * max(dv1 - dv0 + 1, 0);
  int du = du0, dv = dv0;
  for (int k = 0; k < count; ++k) {
    int uu = u0 + du, vv = v0 + dv;
    bool last = du == du1;
    du = last ? du0 : du + 1;
    dv = last ? dv + 1 : dv;
    vec3 ray = vec3((float(uu) - p.cx) / p.fx, (float(vv) - p.cy) / p.fy, 1.0);
    float nd = dot(n, ray);
    if (abs(nd) < 1e-3) continue;
    float t = nc / nd;  // ray depth (ray.z = 1) where it meets the disc plane
    if (t <= 0.05 || distance(t * ray, c) > rad) continue;
    uint pix = uint(vv) * p.width + uint(uu), depth_bin = floatBitsToUint(t) >> p.depth_drop_bits;
    if (depth_bin > texelFetch(keys_seen, int(2u * pix + 1u)).x) continue;
    uint dq = min(uint(distance(vec2(u, v), vec2(uu, vv)) * 16.0), (1u << (32 - VKL_SPLAT_INDEX_BITS)) - 2u);
    uint64_t key = (uint64_t(depth_bin) << 32) | uint64_t((dq << VKL_SPLAT_INDEX_BITS) | i);
    atomicMin(keys[pix], key);
  }
}
