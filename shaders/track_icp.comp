#version 460
// Frame-to-model point-to-plane ICP rows with projective data association (KinectFusion
// Sec. 3.5; ElasticFusion Eq. 1-4). For the current vertex v (camera) and estimate T:
//   v_w = T v, projected into the predicted model view -> v_m, n_m (world);
//   r = n_m . (v_w - v_m),  J = [n_m, v_w x n_m]  for the increment x = (t, w) applied as
//   T <- exp(x) T. Rows without a valid, close, normal-compatible match get weight 0.
#extension GL_GOOGLE_include_directive : require
#include "host_device.h"
#include "fusion_common.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, binding = 0) readonly buffer CurVertex { vec4 cur_vertex[]; };  // camera frame
layout(std430, binding = 1) readonly buffer CurNormal { vec4 cur_normal[]; };
layout(std430, binding = 2) readonly buffer ModelVertex { vec4 model_vertex[]; };  // world frame
layout(std430, binding = 3) readonly buffer ModelNormal { vec4 model_normal[]; };
layout(std430, binding = 4) writeonly buffer Rows { float rows[]; };
layout(push_constant) uniform Push { TrackParams p; };
layout(constant_id = 3) const float SIGMA_A = 0.0012;
layout(constant_id = 4) const float SIGMA_B = 0.0019;
layout(constant_id = 5) const float HUBER_K = 2.0;

void main() {
  uvec2 px = gl_GlobalInvocationID.xy;
  if (px.x >= p.width || px.y >= p.height) return;
  uint pix = px.y * p.width + px.x;
  uint base = pix * VKL_ROW_FLOATS;
  float J[6] = float[6](0, 0, 0, 0, 0, 0);
  float r = 0.0, w = 0.0;
  vec4 v = cur_vertex[pix], n = cur_normal[pix];
  if (v.w > 0.0 && n.w > 0.0) {
    vec3 vw = transformPoint(p.T_world_camera, v.xyz);
    vec3 nw = rotateVector(p.T_world_camera, n.xyz);
    vec3 pm = transformPoint(p.T_model_world, vw);
    if (pm.z > 0.0) {
      int u = int(round(p.fx * pm.x / pm.z + p.cx)), vv = int(round(p.fy * pm.y / pm.z + p.cy));
      if (u >= 0 && vv >= 0 && u < int(p.width) && vv < int(p.height)) {
        uint m = uint(vv) * p.width + uint(u);
        vec4 vm = model_vertex[m], nm = model_normal[m];
        if (vm.w > 0.0 && nm.w > 0.0 && distance(vw, vm.xyz) < p.dist_threshold && dot(nw, nm.xyz) > p.cos_angle) {
          vec3 a = cross(vw, nm.xyz);
          J = float[6](nm.x, nm.y, nm.z, a.x, a.y, a.z);
          r = dot(nm.xyz, vw - vm.xyz);
          float sigma = SIGMA_A + SIGMA_B * (v.z - 0.4) * (v.z - 0.4);
          float e = abs(r) / sigma;
          w = (SIGMA_A / sigma) * (SIGMA_A / sigma) * (e <= HUBER_K ? 1.0 : HUBER_K / e);
        }
      }
    }
  }
  for (int k = 0; k < 6; ++k) rows[base + k] = J[k];
  rows[base + 6] = r;
  rows[base + 7] = w;
}
