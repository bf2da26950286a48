#version 460
// Edge-preserving bilateral filter of a metric depth map (KinectFusion, Newcombe et al. ISMAR'11,
// Sec. 3.1; ElasticFusion filters with the same kernel and keeps raw depth for positions).
// w = exp(-|p-q|^2 / (2 s_s^2) - (D(p)-D(q))^2 / (2 s_d^2)), over valid neighbours in a
// (2r+1)^2 window. Depth outside [depth_min, depth_max] counts as missing (0).
// Each invocation filters RUN horizontally adjacent pixels: their windows share most columns, so
// each neighbour is loaded once for all of them. A CPU device runs 8 (lavapipe pays for every
// scattered load: 169 per pixel alone, 33 in a run of 8); a GPU 1 (its caches serve the
// overlap, and it wants the threads).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "host_device.h"

layout(local_size_x_id = VKL_SPEC_WORKGROUP_X, local_size_y_id = VKL_SPEC_WORKGROUP_Y) in;
layout(binding = 0) uniform samplerBuffer depth_in;
layout(std430, binding = 1) writeonly buffer OutDepth { float depth_out[]; };
layout(push_constant) uniform Push { BilateralParams p; };

layout(constant_id = VKL_SPEC_BILATERAL_RUN) const int RUN = 1;

float fetch(int u, int v) {
  float d = texelFetch(depth_in, v * int(p.width) + u).x;
  return (d >= p.depth_min && d <= p.depth_max) ? d : 0.0;
}

void main() {
  int x0 = int(gl_GlobalInvocationID.x) * RUN, y = int(gl_GlobalInvocationID.y);
  if (x0 >= int(p.width) || y >= int(p.height)) return;
  float centre[RUN], sum[RUN], wsum[RUN];
  [[unroll]] for (int j = 0; j < RUN; ++j) {
    centre[j] = x0 + j < int(p.width) ? fetch(x0 + j, y) : 0.0;
    sum[j] = 0.0;
    wsum[j] = 0.0;
  }
  int u0 = max(x0 - p.radius, 0), u1 = min(x0 + RUN - 1 + p.radius, int(p.width) - 1);
  int v0 = max(y - p.radius, 0), v1 = min(y + p.radius, int(p.height) - 1);
  for (int v = v0; v <= v1; ++v) {
    float dv2 = float((v - y) * (v - y));
    for (int u = u0; u <= u1; ++u) {
      float d = fetch(u, v);
      if (d <= 0.0) continue;
      [[unroll]] for (int j = 0; j < RUN; ++j) {
        int du = u - (x0 + j);
        if (centre[j] <= 0.0 || abs(du) > p.radius) continue;
        float dd = d - centre[j];
        float w = exp(-(float(du * du) + dv2) * p.inv_2sigma_s2 - dd * dd * p.inv_2sigma_d2);
        sum[j] += w * d;
        wsum[j] += w;
      }
    }
  }
  [[unroll]] for (int j = 0; j < RUN; ++j)
    if (x0 + j < int(p.width)) depth_out[y * int(p.width) + x0 + j] = centre[j] > 0.0 ? sum[j] / wsum[j] : 0.0;
}
