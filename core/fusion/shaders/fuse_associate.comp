#version 460
// Surfel fusion, data association (ElasticFusion Sec. 4.2 / Keller et al. 3DV'13 Sec. 4.2):
// each valid pixel looks at the surfels of the index map predicted at the tracked pose in a
// 3x3 neighbourhood, keeps those within depth_window along the ray and with compatible normals,
// and picks the most confident (ties: closest to the ray). The pixel claims that surfel with
// atomicMin on its pixel index, so exactly one (the first) pixel updates a surfel. Pixels with
// no candidate are flagged to create new surfels.
// Each invocation associates RUN horizontally adjacent pixels: their neighbourhoods share most
// columns, so each candidate is fetched and decoded once for all of them (a CPU device runs a
// long run: lavapipe pays for every fetch and decode; a GPU 1, it wants the threads). The
// candidates are visited in the same order for every run length, so the result is the same.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(binding = 0) uniform usamplerBuffer surfels;  // Surfel[] read as texels (fetchSurfel)
layout(binding = 1) uniform usamplerBuffer index_map;
layout(binding = 2) uniform samplerBuffer raw_depth;  // metres, 0: none
layout(binding = 3) uniform samplerBuffer normals;     // camera frame, filtered
layout(std430, binding = 4) buffer Claims { uint claims[]; };                  // per surfel: winning pixel
layout(std430, binding = 5) writeonly buffer NewFlags { uint new_flags[]; };   // per pixel
layout(std430, binding = 6) writeonly buffer Chosen { uint chosen[]; };        // per pixel: its surfel or none
layout(push_constant) uniform Push { FuseParams p; };
layout(constant_id = VKL_SPEC_FUSE_RUN) const int RUN = 1;
const int SPAN = RUN + 2;  // the columns the run's neighbourhoods cover

// One candidate of the index map, decoded: id VKL_EMPTY_KEY where there is none.
struct Candidate {
  uint id;
  vec3 position, normal;
  float conf;
};

Candidate candidate(int uu, int vv) {
  bool inside = uu >= 0 && vv >= 0 && uu < int(p.width) && vv < int(p.height);
  uint id = inside ? texelFetch(index_map, int(uint(vv) * p.width + uint(uu))).x : VKL_EMPTY_KEY;
  Surfel s = fetchSurfel(surfels, id != VKL_EMPTY_KEY ? id : 0u);
  return Candidate(id, vec3(s.x, s.y, s.z), decodeNormal(s.normal), unpackHalf2x16(s.conf_radius).x);
}

bool valid[RUN];
vec3 vw[RUN], nw[RUN], ray[RUN];
uint best[RUN];
float best_conf[RUN], best_dist[RUN];

void main() {
  int x0 = int(gl_GlobalInvocationID.x) * RUN, y = int(gl_GlobalInvocationID.y);
  if (x0 >= int(p.width) || y >= int(p.height)) return;
  [[unroll]] for (int j = 0; j < RUN; ++j) {
    int x = min(x0 + j, int(p.width) - 1);  // past the image's edge: computed, not written
    uint pix = uint(y) * p.width + uint(x);
    vec4 v = rawVertex(texelFetch(raw_depth, int(pix)).x, pix, p.width, p.fx, p.fy, p.cx, p.cy);
    vec4 n = texelFetch(normals, int(pix));
    valid[j] = x0 + j < int(p.width) && v.w > 0.0 && n.w > 0.0 && v.z <= p.max_depth;
    vw[j] = transformPoint(p.T_world_camera, v.xyz);
    nw[j] = rotateVector(p.T_world_camera, n.xyz);
    ray[j] = normalize(vw[j] - vec3(p.T_world_camera[9], p.T_world_camera[10], p.T_world_camera[11]));
    best[j] = VKL_EMPTY_KEY;
    best_conf[j] = -1.0;
    best_dist[j] = 1e30;
  }
  // The candidate tests fold into one bool and the best is kept by selects: lavapipe runs
  // skipped code anyway and pays for every update made under a branch.
  [[unroll]] for (int dv = -1; dv <= 1; ++dv) {
    Candidate row[SPAN];
    [[unroll]] for (int k = 0; k < SPAN; ++k) row[k] = candidate(x0 - 1 + k, y + dv);
    [[unroll]] for (int j = 0; j < RUN; ++j)
      [[unroll]] for (int du = -1; du <= 1; ++du) {
        Candidate c = row[j + du + 1];
        vec3 d = c.position - vw[j];
        float along = dot(d, ray[j]);
        bool near = abs(along) <= p.depth_window, aligned = dot(c.normal, nw[j]) >= p.cos_angle;
        float perp = length(d - along * ray[j]);
        bool better = c.conf > best_conf[j] || (c.conf == best_conf[j] && perp < best_dist[j]);
        bool take = valid[j] && c.id != VKL_EMPTY_KEY && near && aligned && better;
        best[j] = take ? c.id : best[j];
        best_conf[j] = take ? c.conf : best_conf[j];
        best_dist[j] = take ? perp : best_dist[j];
      }
  }
  [[unroll]] for (int j = 0; j < RUN; ++j) {
    if (x0 + j >= int(p.width)) break;
    uint pix = uint(y) * p.width + uint(x0 + j);
    if (best[j] != VKL_EMPTY_KEY) atomicMin(claims[best[j]], pix);
    new_flags[pix] = (valid[j] && best[j] == VKL_EMPTY_KEY) ? 1u : 0u;
    chosen[pix] = best[j];
  }
}
