#version 460
// Label rasteriser, labels + depth mode (what pyrender's segmentation render gives): the depth
// test keeps the nearest surface, whose object id (class | instance << 16) and camera depth
// (metres) land in two colour attachments. No per-object data, no sensor depth test.
#extension GL_GOOGLE_include_directive : require
#include "core/render/layout.h"

layout(early_fragment_tests) in;
layout(location = 0) out uint label;
layout(location = 1) out float depth;
layout(push_constant) uniform Push { LabelDrawParams p; };

void main() {
  label = p.object_id;
  depth = 1.0 / gl_FragCoord.w;  // clip w = camera z
}
