#version 460
// Loop closure / relocalisation: every surfel on the surface of a registered view (projecting
// into the image at its pose within depth_window of the view's predicted surface there)
// becomes active again (last_seen = now), so fusion and tracking continue on the old surface
// instead of growing a second copy. All surfels, not just the one per pixel of the index map:
// the map holds several surfels per pixel footprint.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = 0) buffer Surfels { Surfel surfels[]; };
layout(std430, binding = 1) readonly buffer ViewVertex { vec4 view_vertex[]; };  // world frame, w = 1 valid
layout(push_constant) uniform Push { ReactivateParams p; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= p.surfels) return;
  vec3 c = transformPoint(p.T_camera_world, vec3(surfels[i].x, surfels[i].y, surfels[i].z));
  if (c.z <= 0.05) return;
  int u = int(round(p.fx * c.x / c.z + p.cx)), v = int(round(p.fy * c.y / c.z + p.cy));
  if (u < 0 || v < 0 || u >= int(p.width) || v >= int(p.height)) return;
  vec4 s = view_vertex[uint(v) * p.width + uint(u)];
  if (s.w <= 0.0) return;
  float surface_z = transformPoint(p.T_camera_world, s.xyz).z;
  if (abs(c.z - surface_z) < p.depth_window) surfels[i].last_seen = p.time;
}
