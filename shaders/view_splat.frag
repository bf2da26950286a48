#version 460
#extension GL_GOOGLE_include_directive : require
#include "view_layout.h"

layout(location = 0) in vec2 corner;
layout(location = 1) in vec3 color;
layout(location = 2) in vec3 world;
layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_pick;

void main() {
  if (dot(corner, corner) > 1.0) discard;
  out_color = vec4(color, 1.0);
  out_pick = vec4(world, float(VKL_PICK_MAP));
}
