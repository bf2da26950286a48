#version 460
// Clicked points: a screen-space disc of size_px pixels radius at each point, drawn on top.
#extension GL_GOOGLE_include_directive : require
#include "view_common.glsl"

layout(std430, binding = 0) readonly buffer View { ViewParams view; };

layout(std430, binding = 1) readonly buffer Points { vec4 points[]; };  // xyz world (w unused)
layout(push_constant) uniform Push { ViewDrawParams p; };
layout(location = 0) out vec2 corner;

const vec2 kCorners[6] = vec2[](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));

void main() {
  corner = kCorners[gl_VertexIndex % 6];
  vec3 w = (toMat4(p.T_world_object) * vec4(points[gl_VertexIndex / 6].xyz, 1.0)).xyz;
  vec4 c = projectWorld(view, w);
  c.xy += corner * p.size_px * 2.0 / vec2(view.width, view.height) * c.w;
  c.z = 0.0;  // always on top
  gl_Position = c;
}
