#version 460
// One pyramid level down (factor 2) with a 5x5 binomial kernel [1 4 6 4 1]^2 / 256, centred on
// input pixel (2x, 2y). Depth variant (ElasticFusion pyrDownGaussKernel): missing centre -> 0,
// neighbours missing or more than max_depth_diff from the centre are skipped and the weights
// renormalised, so depth edges are not blurred. Intensity variant: plain Gaussian, skipping
// pixels outside the image and missing ones (negative: the model prediction's holes), -1 where
// the centre is missing.
#extension GL_GOOGLE_include_directive : require
#include "core/kernels/layout.h"

layout(local_size_x_id = VKL_SPEC_WORKGROUP_X, local_size_y_id = VKL_SPEC_WORKGROUP_Y) in;
layout(constant_id = VKL_SPEC_VARIANT) const uint VARIANT = VKL_PYRAMID_DEPTH;
layout(binding = 0) uniform samplerBuffer src;
layout(std430, binding = 1) writeonly buffer OutImage { float dst[]; };
layout(push_constant) uniform Push { PyramidParams p; };

const float kBinomial[5] = float[5](1.0, 4.0, 6.0, 4.0, 1.0);

void main() {
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  if (px.x >= int(p.out_width) || px.y >= int(p.out_height)) return;
  ivec2 c = px * 2;
  float centre = texelFetch(src, int(c.y * int(p.in_width) + c.x)).x;
  float result = VARIANT == VKL_PYRAMID_INTENSITY ? -1.0 : 0.0;
  if (VARIANT == VKL_PYRAMID_INTENSITY ? centre >= 0.0 : centre > 0.0) {
    float sum = 0.0, wsum = 0.0;
    for (int dy = -2; dy <= 2; ++dy) {
      int v = c.y + dy;
      if (v < 0 || v >= int(p.in_height)) continue;
      for (int dx = -2; dx <= 2; ++dx) {
        int u = c.x + dx;
        if (u < 0 || u >= int(p.in_width)) continue;
        float val = texelFetch(src, int(v * int(p.in_width) + u)).x;
        if (VARIANT == VKL_PYRAMID_DEPTH && (val <= 0.0 || abs(val - centre) > p.max_depth_diff)) continue;
        if (VARIANT == VKL_PYRAMID_INTENSITY && val < 0.0) continue;
        float w = kBinomial[dx + 2] * kBinomial[dy + 2];
        sum += w * val;
        wsum += w;
      }
    }
    result = sum / wsum;
  }
  dst[px.y * int(p.out_width) + px.x] = result;
}
