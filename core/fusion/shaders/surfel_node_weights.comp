#version 460
// Loop closure: the deformation nodes of every surfel and their weights (ElasticFusion IJRR'16
// Sec. 5.1, weights as Sumner et al. SIGGRAPH'07 Eq. 3): among the p.candidates nodes created
// nearest in time to the surfel, the 4 nearest in space; w_j = (1 - |v - g_j| / d_max)^2,
// normalised, d_max the distance to the 5th nearest. Ties go to the lower node index. CPU
// reference: DeformationGraph::weightsFor (in double).
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"

layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Surfels { Surfel surfels[]; };
layout(std430, binding = 1) readonly buffer Nodes { NodePoint nodes[]; };  // sorted by time
layout(std430, binding = 2) writeonly buffer Weights { SurfelNodes weights[]; };
layout(push_constant) uniform Push { NodeWeightParams p; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= p.surfels) return;
  Surfel s = surfels[i];
  vec3 v = vec3(s.x, s.y, s.z);
  // The first node created at or after the surfel (lower bound on time), then a window of
  // p.candidates nodes centred there, shifted inside the node list.
  uint lo = 0, hi = p.nodes;
  while (lo < hi) {
    uint mid = (lo + hi) / 2;
    if (nodes[mid].time < s.init_time) lo = mid + 1; else hi = mid;
  }
  uint first = min(lo > p.candidates / 2 ? lo - p.candidates / 2 : 0u, p.nodes - p.candidates);
  // The 5 nearest (distance, index), kept sorted by insertion.
  float best_d[5] = float[5](1e30, 1e30, 1e30, 1e30, 1e30);
  uint best_j[5] = uint[5](0u, 0u, 0u, 0u, 0u);
  for (uint j = first; j < first + p.candidates; ++j) {
    float d = distance(v, vec3(nodes[j].x, nodes[j].y, nodes[j].z));
    if (d >= best_d[4]) continue;
    int k = 4;
    while (k > 0 && d < best_d[k - 1]) {
      best_d[k] = best_d[k - 1];
      best_j[k] = best_j[k - 1];
      --k;
    }
    best_d[k] = d;
    best_j[k] = j;
  }
  float d_max = best_d[4], sum = 0.0;
  SurfelNodes w;
  for (int k = 0; k < 4; ++k) {
    float x = d_max > 0.0 ? 1.0 - best_d[k] / d_max : 0.0;
    w.node[k] = best_j[k];
    w.weight[k] = x * x;
    sum += x * x;
  }
  for (int k = 0; k < 4; ++k) w.weight[k] = sum > 1e-12 ? w.weight[k] / sum : 0.25;
  weights[i] = w;
}
