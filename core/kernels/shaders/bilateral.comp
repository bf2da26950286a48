#version 460
// Edge-preserving bilateral filter of a metric depth map (KinectFusion, Newcombe et al. ISMAR'11,
// Sec. 3.1; ElasticFusion filters with the same kernel and keeps raw depth for positions).
// w = exp(-|p-q|^2 / (2 s_s^2) - (D(p)-D(q))^2 / (2 s_d^2)), over valid neighbours in a
// (2r+1)^2 window. Depth outside [depth_min, depth_max] counts as missing (0).
// Each invocation filters RUN horizontally adjacent pixels: their windows share most columns, so
// each neighbour is loaded once for all of them. A CPU device runs a long run (lavapipe pays for
// every scattered load: 169 per pixel alone, 33 in a run of 8, 23 in a run of 16; the run
// lengths tried are in docs/benchmarks.md); a GPU 1 (its caches serve the overlap, and it wants
// the threads). The radius is a specialization constant so that the column loops unroll: a
// window row then lives in registers and every pixel evaluates only its own 2r+1 taps (lavapipe
// runs both sides of a branch, so a skipped tap costs as much as one done).
// LATTICE 2 keeps only the taps with du + dv even (85 of 169 at r = 6), LATTICE 4 those with du
// and dv even (49): the spatial Gaussian (sigma 4.5 px) is as well sampled on either lattice,
// with a half or a quarter of the weights to evaluate (and, at 4, half the rows to load). Rows go
// in pairs so that each row's parity is a constant and its skipped taps are compiled out.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "core/kernels/layout.h"

layout(local_size_x_id = VKL_SPEC_WORKGROUP_X, local_size_y_id = VKL_SPEC_WORKGROUP_Y) in;
layout(binding = 0) uniform samplerBuffer depth_in;
layout(std430, binding = 1) writeonly buffer OutDepth { float depth_out[]; };
layout(push_constant) uniform Push { BilateralParams p; };

layout(constant_id = VKL_SPEC_BILATERAL_RUN) const int RUN = 1;
layout(constant_id = VKL_SPEC_BILATERAL_RADIUS) const int R = 6;
layout(constant_id = VKL_SPEC_BILATERAL_LATTICE) const int LATTICE = 2;
const int SPAN = RUN + 2 * R;  // the columns a window row of the run covers

float fetch(int u, int v) {
  float d = texelFetch(depth_in, v * int(p.width) + u).x;
  return (d >= p.depth_min && d <= p.depth_max) ? d : 0.0;
}

float centre[RUN], sum[RUN], wsum[RUN];

// Window row y + dv (all its pixels missing outside the image); parity: dv's, a constant at
// each call.
void row(int x0, int y, int dv, int parity) {
  if (LATTICE == 4 && parity != 0) return;
  int v = y + dv;
  bool inside = v >= 0 && v < int(p.height);
  float dv2 = float(dv * dv), vals[SPAN];
  [[unroll]] for (int k = 0; k < SPAN; ++k) {
    int u = x0 - R + k;  // columns outside the image count as missing
    vals[k] = inside && u >= 0 && u < int(p.width) ? fetch(u, v) : 0.0;
  }
  [[unroll]] for (int j = 0; j < RUN; ++j)
    [[unroll]] for (int du = -R; du <= R; ++du) {
      if (LATTICE == 2 && ((du + parity) & 1) != 0) continue;
      if (LATTICE == 4 && (du & 1) != 0) continue;
      float d = vals[j + du + R], dd = d - centre[j];
      float w = exp(-(float(du * du) + dv2) * p.inv_2sigma_s2 - dd * dd * p.inv_2sigma_d2);
      w = d > 0.0 ? w : 0.0;
      sum[j] += w * d;
      wsum[j] += w;
    }
}

void main() {
  int x0 = int(gl_GlobalInvocationID.x) * RUN, y = int(gl_GlobalInvocationID.y);
  if (x0 >= int(p.width) || y >= int(p.height)) return;
  [[unroll]] for (int j = 0; j < RUN; ++j) {
    centre[j] = x0 + j < int(p.width) ? fetch(x0 + j, y) : 0.0;
    sum[j] = 0.0;
    wsum[j] = 0.0;
  }
  for (int dv = -R; dv < R; dv += 2) {
    row(x0, y, dv, R & 1);
    row(x0, y, dv + 1, (R + 1) & 1);
  }
  row(x0, y, R, R & 1);
  [[unroll]] for (int j = 0; j < RUN; ++j)
    if (x0 + j < int(p.width)) depth_out[y * int(p.width) + x0 + j] = centre[j] > 0.0 ? sum[j] / wsum[j] : 0.0;
}
