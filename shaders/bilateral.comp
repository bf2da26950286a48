#version 460
// Edge-preserving bilateral filter of a metric depth map (KinectFusion, Newcombe et al. ISMAR'11,
// Sec. 3.1; ElasticFusion filters with the same kernel and keeps raw depth for positions).
// w = exp(-|p-q|^2 / (2 s_s^2) - (D(p)-D(q))^2 / (2 s_d^2)), over valid neighbours in a
// (2r+1)^2 window. Depth outside [depth_min, depth_max] counts as missing (0).
#extension GL_GOOGLE_include_directive : require
#include "host_device.h"

layout(local_size_x_id = VKL_SPEC_WORKGROUP_X, local_size_y_id = VKL_SPEC_WORKGROUP_Y) in;
layout(std430, binding = 0) readonly buffer InDepth { float depth_in[]; };
layout(std430, binding = 1) writeonly buffer OutDepth { float depth_out[]; };
layout(push_constant) uniform Push { BilateralParams p; };

float fetch(int u, int v) {
  float d = depth_in[v * int(p.width) + u];
  return (d >= p.depth_min && d <= p.depth_max) ? d : 0.0;
}

void main() {
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  if (px.x >= int(p.width) || px.y >= int(p.height)) return;
  float centre = fetch(px.x, px.y);
  float result = 0.0;
  if (centre > 0.0) {
    int u0 = max(px.x - p.radius, 0), u1 = min(px.x + p.radius, int(p.width) - 1);
    int v0 = max(px.y - p.radius, 0), v1 = min(px.y + p.radius, int(p.height) - 1);
    float sum = 0.0, wsum = 0.0;
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        float d = fetch(u, v);
        if (d <= 0.0) continue;
        float ds = float((u - px.x) * (u - px.x) + (v - px.y) * (v - px.y));
        float dd = d - centre;
        float w = exp(-ds * p.inv_2sigma_s2 - dd * dd * p.inv_2sigma_d2);
        sum += w * d;
        wsum += w;
      }
    }
    result = sum / wsum;
  }
  depth_out[px.y * int(p.width) + px.x] = result;
}
