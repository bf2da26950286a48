#version 460
// Loop closure: applies the deformation graph to every surfel (ElasticFusion Sec. 5.1):
//   v' = sum_j w_j (R_j (v - g_j) + g_j + t_j),  n' = normalize(sum_j w_j R_j^-T n).
// Node indices and weights per surfel come from surfel_node_weights.comp, in the same order as
// the surfel buffer; the CPU reference is DeformationGraph::deformPoint.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = 0) buffer Surfels { Surfel surfels[]; };
layout(std430, binding = 1) readonly buffer Weights { SurfelNodes weights[]; };
layout(std430, binding = 2) readonly buffer Nodes { DeformNode nodes[]; };
layout(push_constant) uniform Push { DeformParams p; };

mat3 mat3From(float m[9]) { return mat3(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]); }

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= p.count) return;
  Surfel s = surfels[i];
  SurfelNodes w = weights[i];
  vec3 v = vec3(s.x, s.y, s.z), n = decodeNormal(s.normal);
  vec3 v_out = vec3(0.0), n_out = vec3(0.0);
  for (int j = 0; j < 4; ++j) {
    DeformNode nd = nodes[w.node[j]];
    vec3 g = vec3(nd.g[0], nd.g[1], nd.g[2]), t = vec3(nd.t[0], nd.t[1], nd.t[2]);
    v_out += w.weight[j] * (mat3From(nd.R) * (v - g) + g + t);
    n_out += w.weight[j] * (mat3From(nd.R_inv_t) * n);
  }
  s.x = v_out.x;
  s.y = v_out.y;
  s.z = v_out.z;
  s.normal = encodeNormal(normalize(n_out));
  surfels[i] = s;
}
