#version 460
// Line segments (the gizmo): each a screen-space quad size_px wide, drawn on top.
#extension GL_GOOGLE_include_directive : require
#include "view_common.glsl"

layout(std430, binding = 0) readonly buffer View { ViewParams view; };
layout(std430, binding = 1) readonly buffer Points { vec4 points[]; };  // xyz world, two per segment
layout(push_constant) uniform Push { ViewDrawParams p; };

// (along the segment, across it) of the quad's two triangles.
const vec2 kCorners[6] = vec2[](vec2(0, -1), vec2(1, -1), vec2(1, 1), vec2(0, -1), vec2(1, 1), vec2(0, 1));

void main() {
  uint segment = gl_VertexIndex / 6;
  vec4 a = projectWorld(view, points[2 * segment].xyz), b = projectWorld(view, points[2 * segment + 1].xyz);
  // A segment reaching behind the camera is dropped (all corners at one point outside the view):
  // the gizmo sits in front of the camera, and clipping one end would bend it.
  if (a.w <= view.near_m || b.w <= view.near_m) {
    gl_Position = vec4(2.0, 2.0, 0.0, 1.0);
    return;
  }
  vec2 half_size = 0.5 * vec2(view.width, view.height);
  vec2 pa = a.xy / a.w * half_size, pb = b.xy / b.w * half_size;  // pixels from the view's centre
  vec2 dir = pb - pa;
  dir = length(dir) > 1e-6 ? normalize(dir) : vec2(1.0, 0.0);
  vec2 k = kCorners[gl_VertexIndex % 6];
  vec2 q = mix(pa, pb, k.x) + vec2(-dir.y, dir.x) * (0.5 * p.size_px * k.y);
  gl_Position = vec4(q / half_size, 0.0, 1.0);  // depth 0: on top
}
