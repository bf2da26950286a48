#version 460
// Surfel splats: each surfel is a disc of its radius in its tangent plane, drawn as two
// triangles (6 vertices, no vertex buffer); the fragment stage cuts the disc out.
#extension GL_GOOGLE_include_directive : require
#include "view_common.glsl"

layout(std430, binding = 1) readonly buffer Surfels { ViewSurfel surfels[]; };

layout(location = 0) out vec2 corner;
layout(location = 1) out vec3 color;
layout(location = 2) out vec3 world;

const vec2 kCorners[6] = vec2[](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));

void main() {
  ViewSurfel s = surfels[gl_VertexIndex / 6];
  corner = kCorners[gl_VertexIndex % 6];
  vec3 n = vec3(s.nx, s.ny, s.nz);
  vec3 t1 = normalize(cross(n, abs(n.x) < 0.9 ? vec3(1, 0, 0) : vec3(0, 1, 0)));
  vec3 t2 = cross(n, t1);
  world = vec3(s.px, s.py, s.pz) + s.radius * (corner.x * t1 + corner.y * t2);
  if (view.mode == VKL_VIEW_NORMALS) {
    color = 0.5 * n + 0.5;
  } else {
    color = unpackUnorm4x8(s.rgba).rgb;
  }
  gl_Position = projectWorld(world);
}
