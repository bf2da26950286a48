#version 460
// Surfel fusion, data association (ElasticFusion Sec. 4.2 / Keller et al. 3DV'13 Sec. 4.2):
// each valid pixel looks at the surfels of the index map predicted at the tracked pose in a
// 3x3 neighbourhood, keeps those within depth_window along the ray and with compatible normals,
// and picks the most confident (ties: closest to the ray). The pixel claims that surfel with
// atomicMin on its pixel index, so exactly one (the first) pixel updates a surfel. Pixels with
// no candidate are flagged to create new surfels.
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

void main() {
  uvec2 px = gl_GlobalInvocationID.xy;
  if (px.x >= p.width || px.y >= p.height) return;
  uint pix = px.y * p.width + px.x;
  vec4 v = rawVertex(texelFetch(raw_depth, int(pix)).x, pix, p.width, p.fx, p.fy, p.cx, p.cy);
  vec4 n = texelFetch(normals, int(pix));
  bool valid = v.w > 0.0 && n.w > 0.0 && v.z <= p.max_depth;
  uint best = VKL_EMPTY_KEY;
  if (valid) {
    vec3 vw = transformPoint(p.T_world_camera, v.xyz);
    vec3 nw = rotateVector(p.T_world_camera, n.xyz);
    vec3 ray = normalize(vw - vec3(p.T_world_camera[9], p.T_world_camera[10], p.T_world_camera[11]));
    float best_conf = -1.0, best_dist = 1e30;
    // The candidate tests fold into one bool and the best is kept by selects: lavapipe runs
    // skipped code anyway and pays for every update made under a branch.
    [[unroll]] for (int dv = -1; dv <= 1; ++dv)
      [[unroll]] for (int du = -1; du <= 1; ++du) {
        int uu = int(px.x) + du, vv = int(px.y) + dv;
        bool inside = uu >= 0 && vv >= 0 && uu < int(p.width) && vv < int(p.height);
        uint id = inside ? texelFetch(index_map, int(uint(vv) * p.width + uint(uu))).x : VKL_EMPTY_KEY;
        bool found = id != VKL_EMPTY_KEY;
        Surfel s = fetchSurfel(surfels, found ? id : 0u);
        vec3 d = vec3(s.x, s.y, s.z) - vw;
        float along = dot(d, ray);
        bool near = abs(along) <= p.depth_window, aligned = dot(decodeNormal(s.normal), nw) >= p.cos_angle;
        float perp = length(d - along * ray);
        float conf = unpackHalf2x16(s.conf_radius).x;
        bool better = conf > best_conf || (conf == best_conf && perp < best_dist);
        bool take = found && near && aligned && better;
        best = take ? id : best;
        best_conf = take ? conf : best_conf;
        best_dist = take ? perp : best_dist;
      }
    if (best != VKL_EMPTY_KEY) atomicMin(claims[best], pix);
  }
  new_flags[pix] = (valid && best == VKL_EMPTY_KEY) ? 1u : 0u;
  chosen[pix] = best;
}
