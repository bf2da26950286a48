#version 460
// Label rasteriser, labels + depth mode, in compute (for CPU devices: llvmpipe's graphics front
// end sets up and bins triangles on one thread, and scanned meshes are tens of thousands of
// triangles of a pixel or two). One invocation per triangle tests the pixel centres of its
// projected box against the three planes through the camera centre and the triangle's edges,
// and keeps the nearest surface of every pixel by a 64-bit atomicMin on
// (~(float bits of 1 / depth) << 32 | ~object id): the bits of a positive float order like the
// floats, so the nearest surface has the smallest key, and the buffer's all-ones clear value
// reads back as id 0 and no depth (render::LabelView decodes).
//
// Coverage is the graphics rule: pixel u's centre is at u (label.vert's mapping); a centre on a
// shared edge belongs to exactly one of its triangles (the edge's plane normals are exact
// negatives, and ties go by the normal's sign), so meshes are watertight. Depth is the exact
// ray-plane intersection, the perspective-correct value the graphics path interpolates.
// In the CLIP variant (clusters the near plane may cut) triangles crossing it are clipped for
// their box; pixels nearer than near_m are dropped, as the graphics clip does.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "core/render/layout.h"

// One workgroup per cluster of triangles and frame (render::detail::kClusterTriangles), from the
// host's list of clusters that may show a pixel in that frame.
layout(local_size_x = 64) in;
layout(constant_id = VKL_SPEC_VARIANT) const bool CLIP = true;

// Per triangle two texels: its vertices in 21-bit steps of the mesh's box
// (render::detail::PackedMesh).
layout(binding = 0) uniform usamplerBuffer triangles;
// Per [frame][object] the 3x4 rows of T_camera_object * (the steps to metres): camera
// coordinates = rows * (steps, 1). Three texels (a storage-buffer load, even at an index
// uniform over the group, is a loop over the SIMD lanes on lavapipe).
layout(binding = 1) uniform samplerBuffer poses;
layout(binding = 2) uniform usamplerBuffer work;  // cluster | frame << 22
layout(std430, binding = 3) buffer Keys { uint64_t keys[]; };  // [frame][pixel]
layout(push_constant) uniform Push { LabelRasterParams p; };

// Coordinate k (0..8) of the triangle's bits.
uint coord(uvec4 a, uvec4 b, int k) {
  uint w[8] = uint[8](a.x, a.y, a.z, a.w, b.x, b.y, b.z, b.w);
  int bit = 21 * k, i = bit >> 5, sh = bit & 31;
  uint lo = w[i] >> sh;
  return (sh + 21 > 32 ? lo | (w[i + 1] << (32 - sh)) : lo) & 0x1fffffu;
}
vec3 vertex(vec4 r0, vec4 r1, vec4 r2, uvec4 a, uvec4 b, int k) {
  vec4 o = vec4(float(coord(a, b, 3 * k)), float(coord(a, b, 3 * k + 1)), float(coord(a, b, 3 * k + 2)), 1.0);
  return vec3(dot(r0, o), dot(r1, o), dot(r2, o));
}

// gallivm runs both sides of a branch under lane masks, so every line below costs every
// triangle: the code is kept short and divisions few.

// Grows the projected box by vertex a if it is in front of the near plane, and by the point
// where edge a-b crosses that plane (projected at z = near_m): over the three edges, the box of
// the triangle's part in front of it.
void growEdge(vec3 a, vec3 b, inout vec4 box) {
  vec2 f = vec2(p.fx, p.fy), c = vec2(p.cx, p.cy);
  vec2 qa = f * a.xy * (1.0 / a.z) + c;
  if (!CLIP) {  // the host saw the whole cluster in front of the near plane
    box = vec4(min(box.xy, qa), max(box.zw, qa));
    return;
  }
  vec2 qx = f * mix(a.xy, b.xy, (p.near_m - a.z) / (b.z - a.z)) * (1.0 / p.near_m) + c;
  bool fa = a.z >= p.near_m, fb = b.z >= p.near_m;
  vec2 lo = min(fa ? qa : box.xy, fa != fb ? qx : box.xy), hi = max(fa ? qa : box.zw, fa != fb ? qx : box.zw);
  box = vec4(min(box.xy, lo), max(box.zw, hi));
}

// Edge plane through the camera centre as a function of pixel (u, v): n . ((u - cx) / fx,
// (v - cy) / fy, 1) = a u + b v + c. Negating n negates a, b and c exactly.
vec3 edgeFn(vec3 n) {
  float a = n.x * p.inv_fx, b = n.y * p.inv_fy;
  return vec3(a, b, n.z - a * p.cx - b * p.cy);
}
// Whether a centre exactly on the edge belongs to this side (the other side's plane is the
// exact negative, so one of the two takes it).
bool tieInside(vec3 e) { return e.x > 0.0 || (e.x == 0.0 && e.y > 0.0); }
bool inside(vec3 e, bool tie, float u, float v) {
  float s = e.x * u + e.y * v + e.z;
  return tie ? s >= 0.0 : s > 0.0;
}

void main() {
  uint item = texelFetch(work, int(p.work_first + gl_WorkGroupID.x)).x;
  uint t = (item & 0x3fffffu) * gl_WorkGroupSize.x + gl_LocalInvocationID.x, frame = item >> 22;
  if (t >= p.triangle_count) return;
  int q = int(3u * (frame * p.objects + p.object));
  vec4 r0 = texelFetch(poses, q), r1 = texelFetch(poses, q + 1), r2 = texelFetch(poses, q + 2);
  uvec4 a = texelFetch(triangles, int(2u * t)), b = texelFetch(triangles, int(2u * t + 1u));
  vec3 v0 = vertex(r0, r1, r2, a, b, 0), v1 = vertex(r0, r1, r2, a, b, 1), v2 = vertex(r0, r1, r2, a, b, 2);
  if (max(v0.z, max(v1.z, v2.z)) < p.near_m) return;
  // n . v0 = det(v0, v1, v2): positive when the camera sees the triangle's back (the side its
  // counter-clockwise normal points away from), which closed meshes skip like the graphics path.
  vec3 n = cross(v1 - v0, v2 - v0);
  float facing = dot(n, v0);
  if (facing == 0.0 || (p.cull_back_faces != 0u && facing > 0.0)) return;
  // A ray through the triangle is on the same side of all three edge planes as the determinant.
  float s = facing > 0.0 ? 1.0 : -1.0;
  vec3 e0 = edgeFn(s * cross(v0, v1)), e1 = edgeFn(s * cross(v1, v2)), e2 = edgeFn(s * cross(v2, v0));

  vec4 box = vec4(1e30, 1e30, -1e30, -1e30);
  growEdge(v0, v1, box);
  growEdge(v1, v2, box);
  growEdge(v2, v0, box);
  int w = int(p.image_width), h = int(p.image_height);
  // Pixel centres inside the box, a hair wider (the plane tests decide), clamped to the image.
  int x0 = max(int(ceil(box.x - 1e-3)), 0), x1 = min(int(floor(box.z + 1e-3)), w - 1);
  int y0 = max(int(ceil(box.y - 1e-3)), 0), y1 = min(int(floor(box.w + 1e-3)), h - 1);
  if (x0 > x1 || y0 > y1) return;

  // Depth along the ray of pixel (u, v): z = (n . v0) / (n . ray), with n . ray = a u + b v + c.
  vec3 dz = edgeFn(n) * (1.0 / facing);
  bool t0 = tieInside(e0), t1 = tieInside(e1), t2 = tieInside(e2);
  uint64_t id_bits = uint64_t(~p.object_id);
  uint base = frame * uint(w * h);
  // The box's pixels row by row; (fu, fv) the centre, i its key.
  float fx0 = float(x0), fx1 = float(x1), fy1 = float(y1);
  uint i = base + uint(y0 * w + x0), row_skip = uint(w - (x1 - x0));
  for (float fu = fx0, fv = float(y0); fv <= fy1; ++i) {
    if (inside(e0, t0, fu, fv) && inside(e1, t1, fu, fv) && inside(e2, t2, fu, fv)) {
      float iz = dz.x * fu + dz.y * fv + dz.z;
      // In front of the near plane: always so for a cluster the host saw wholly in front.
      if (!CLIP || (iz > 0.0 && iz * p.near_m <= 1.0))
        atomicMin(keys[i], (uint64_t(~floatBitsToUint(iz)) << 32) | id_bits);
    }
    if (++fu > fx1) fu = fx0, ++fv, i += row_skip - 1u;
  }
}
