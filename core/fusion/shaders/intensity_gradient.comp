#version 460
// (I, dI/du, dI/dv, 0) per pixel of one intensity pyramid level: central differences, 0 on the
// 1-pixel border (the photometric term samples only inside it). Precomputed once per frame so a
// bilinear sample of intensity and gradient is 4 reads in track_terms.comp instead of 20. Checked
// through the tracker: fusion::trackingSystemReference differentiates the intensity itself.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"

layout(local_size_x = 16, local_size_y = 16) in;
layout(binding = 0) uniform samplerBuffer intensity;
layout(std430, binding = 1) writeonly buffer Gradient { vec4 gradient[]; };
layout(push_constant) uniform Push { ImageParams p; };

float at(uint x, uint y) { return texelFetch(intensity, int(y * p.width + x)).x; }

void main() {
  uvec2 q = gl_GlobalInvocationID.xy;
  if (q.x >= p.width || q.y >= p.height) return;
  vec2 g = vec2(0.0);
  if (q.x > 0 && q.y > 0 && q.x + 1 < p.width && q.y + 1 < p.height)
    g = 0.5 * vec2(at(q.x + 1, q.y) - at(q.x - 1, q.y), at(q.x, q.y + 1) - at(q.x, q.y - 1));
  gradient[q.y * p.width + q.x] = vec4(at(q.x, q.y), g, 0.0);
}
