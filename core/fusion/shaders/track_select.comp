#version 460
// The photometric term's pixels of one model prediction level (ElasticFusion's RGB term uses
// only pixels whose intensity gradient reaches minimumGradientMagnitudes, 5 / 3 / 1 grey levels
// per pixel from the finest level): predicted pixels whose model intensity has a central-
// difference gradient of at least min_gradient (all four neighbours predicted, inside the
// 1-pixel border). EF tests the current image at the projected pixel, which moves every
// iteration; the model's own gradient fixes the set once a frame, so track_terms.comp iterates
// over a compacted list and skips flat regions instead of masking them (lavapipe runs masked
// lanes anyway). Run only for a level with a threshold (ModelPredictor::recordMaps). On the
// tracker's checkerboard (FusionConfig::icp_checkerboard_min_pixels) only pixels with x + y even.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"

layout(local_size_x = 16, local_size_y = 16) in;
layout(binding = 0) uniform samplerBuffer model_vertex;
layout(binding = 1) uniform samplerBuffer model_intensity;  // -1: nothing predicted
layout(std430, binding = 2) writeonly buffer Flags { uint flags[]; };
layout(push_constant) uniform Push { TrackSelectParams p; };

float at(uint x, uint y) { return texelFetch(model_intensity, int(y * p.width + x)).x; }

void main() {
  uvec2 q = gl_GlobalInvocationID.xy;
  if (q.x >= p.width || q.y >= p.height) return;
  uint pix = q.y * p.width + q.x;
  bool inside = q.x > 0 && q.y > 0 && q.x + 1 < p.width && q.y + 1 < p.height;
  float l = inside ? at(q.x - 1, q.y) : -1.0, r = inside ? at(q.x + 1, q.y) : -1.0;
  float u = inside ? at(q.x, q.y - 1) : -1.0, d = inside ? at(q.x, q.y + 1) : -1.0;
  vec2 g = 0.5 * vec2(r - l, d - u);
  bool ok = texelFetch(model_vertex, int(pix)).w > 0.0 && at(q.x, q.y) >= 0.0 && min(min(l, r), min(u, d)) >= 0.0 &&
            dot(g, g) >= p.min_gradient * p.min_gradient && (p.checkerboard == 0u || ((q.x + q.y) & 1u) == 0u);
  flags[pix] = ok ? 1u : 0u;
}
