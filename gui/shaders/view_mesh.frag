#version 460
#extension GL_GOOGLE_include_directive : require
#include "gui/layout.h"

layout(location = 0) in vec3 world;
layout(location = 1) in vec3 normal_camera;
layout(location = 2) in vec3 point_camera;
layout(push_constant) uniform Push { ViewDrawParams p; };
layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_pick;

void main() {
  // Headlight: both faces lit, so open scans and inverted normals still read as a surface.
  float lit = abs(dot(normalize(normal_camera), normalize(point_camera)));
  out_color = vec4(vec3(p.r, p.g, p.b) * (0.3 + 0.7 * lit), p.a);
  out_pick = vec4(world, float(p.pick_id));
}
