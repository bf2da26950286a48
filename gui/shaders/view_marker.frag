#version 460
#extension GL_GOOGLE_include_directive : require
#include "gui/layout.h"

layout(location = 0) in vec2 corner;
layout(push_constant) uniform Push { ViewDrawParams p; };
layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_pick;  // not written (color_writes), declared for the interface

void main() {
  float r = length(corner);
  if (r > 1.0) discard;
  out_color = r > 0.7 ? vec4(0.0, 0.0, 0.0, 1.0) : vec4(p.r, p.g, p.b, 1.0);  // dark rim
  out_pick = vec4(0.0);
}
