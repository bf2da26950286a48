#version 460
#extension GL_GOOGLE_include_directive : require
#include "gui/layout.h"

layout(push_constant) uniform Push { ViewDrawParams p; };
layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_pick;  // not written (color_writes), declared for the interface

void main() {
  out_color = vec4(p.r, p.g, p.b, 1.0);
  out_pick = vec4(0.0);
}
