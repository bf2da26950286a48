#version 460
// One Gauss-Newton step of the tracker, on the GPU so the iterations need no CPU round trip:
// sums the terms pass's partial systems (fixed order), solves (J^T J) x = -J^T r by LDL^T on the
// Jacobi-scaled system (unit diagonal keeps float accurate: the scaled condition is what
// matters), and applies T <- exp(x) T. CPU reference: fusion::applyTrackingStep (tracking_reference.h).
// Below 6 ICP inliers, or on a non-finite step, it applies nothing and skips the rest of the level;
// a converged step also skips the rest of the level: the next terms pass, dispatched
// indirectly, then gets no workgroups (next_groups), until the level's last step clears `skip`.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"

layout(local_size_x = 32) in;
layout(std430, binding = 0) readonly buffer Partials { float partials[]; };
layout(std430, binding = 1) buffer State { TrackState state; };
layout(std430, binding = 2) writeonly buffer Next { uint next_groups[3]; };  // VkDispatchIndirectCommand
layout(push_constant) uniform Push { TrackParams p; };

shared float total[VKL_REDUCE_VALUES];

mat3 rodrigues(vec3 w) {
  float angle = length(w);
  if (angle < 1e-12) return mat3(1.0);
  vec3 k = w / angle;
  mat3 K = mat3(0.0, k.z, -k.y, -k.z, 0.0, k.x, k.y, -k.x, 0.0);  // column-major [k]x
  return mat3(1.0) + sin(angle) * K + (1.0 - cos(angle)) * (K * K);
}

void step();

void main() {
  if (state.skip == 0u) step();
  barrier();
  if (gl_LocalInvocationID.x != 0u) return;
  if (p.level_end != 0u) state.skip = 0u;
  next_groups[0] = state.skip != 0u ? 0u : p.groups;
}

void step() {
  uint t = gl_LocalInvocationID.x;
  if (t < VKL_REDUCE_VALUES) {
    float s = 0.0;
    for (uint g = 0; g < p.groups; ++g) s += partials[g * VKL_REDUCE_STRIDE + t];
    total[t] = s;
    state.system[t] = s;
  }
  barrier();
  if (t != 0u) return;

  float A[6][6];
  float b[6];
  int k = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j) {
      A[i][j] = total[k];
      A[j][i] = total[k];
      ++k;
    }
  for (int i = 0; i < 6; ++i) b[i] = -total[21 + i];
  bool ok = total[28] >= 6.0;
  float s[6];
  for (int i = 0; i < 6; ++i) {
    ok = ok && A[i][i] > 0.0;
    s[i] = ok ? inversesqrt(A[i][i]) : 0.0;
  }
  // LDL^T of S A S (S = diag(s)), in place in the lower triangle.
  float D[6];
  for (int j = 0; j < 6 && ok; ++j) {
    float d = A[j][j] * s[j] * s[j];
    for (int m = 0; m < j; ++m) d -= A[j][m] * A[j][m] * D[m];
    ok = d > 1e-12;
    D[j] = d;
    for (int i = j + 1; i < 6 && ok; ++i) {
      float l = A[i][j] * s[i] * s[j];
      for (int m = 0; m < j; ++m) l -= A[i][m] * A[j][m] * D[m];
      A[i][j] = l / d;
    }
  }
  float y[6];
  if (ok) {
    for (int i = 0; i < 6; ++i) {  // L y = S b
      y[i] = b[i] * s[i];
      for (int m = 0; m < i; ++m) y[i] -= A[i][m] * y[m];
    }
    for (int i = 0; i < 6; ++i) y[i] /= D[i];
    for (int i = 5; i >= 0; --i)  // L^T z = y, x = S z
      for (int m = i + 1; m < 6; ++m) y[i] -= A[m][i] * y[m];
    for (int i = 0; i < 6; ++i) {
      y[i] *= s[i];
      ok = ok && !isnan(y[i]) && !isinf(y[i]);
    }
  }
  if (!ok) {
    state.skip = 1u;
    return;
  }
  vec3 dt = vec3(y[0], y[1], y[2]), dw = vec3(y[3], y[4], y[5]);
  mat3 dR = rodrigues(dw);
  mat3 R = mat3(state.T_world_camera[0], state.T_world_camera[1], state.T_world_camera[2],
                state.T_world_camera[3], state.T_world_camera[4], state.T_world_camera[5],
                state.T_world_camera[6], state.T_world_camera[7], state.T_world_camera[8]);
  vec3 tr = vec3(state.T_world_camera[9], state.T_world_camera[10], state.T_world_camera[11]);
  R = dR * R;
  tr = dR * tr + dt;
  // Re-orthonormalise (Gram-Schmidt) so float round-off does not accumulate over iterations.
  vec3 c0 = normalize(R[0]);
  vec3 c1 = normalize(R[1] - dot(R[1], c0) * c0);
  vec3 c2 = cross(c0, c1);
  float outT[12] = float[12](c0.x, c0.y, c0.z, c1.x, c1.y, c1.z, c2.x, c2.y, c2.z, tr.x, tr.y, tr.z);
  state.T_world_camera = outT;
  state.solves[p.level] += 1u;
  if (length(dt) < p.min_step && length(dw) < p.min_step) state.skip = 1u;
}
