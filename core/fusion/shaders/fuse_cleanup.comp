#version 460
// Map cleanup (ElasticFusion Sec. 4.2): keep[i] = 0 removes
//  - unstable surfels (confidence below the threshold) not updated within unstable_window
//    frames (ElasticFusion's copy_unstable: 20), and
//  - free-space violations: unstable surfels seen at this frame clearly in front of the
//    measured surface (the sensor looks through them).
// Compaction of the keep flags is stable, so the map stays in creation order.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
layout(binding = 0) uniform usamplerBuffer surfels;  // Surfel[] read as texels (fetchSurfel)
layout(binding = 1) uniform samplerBuffer raw_depth;  // metres, 0: none
layout(std430, binding = 2) writeonly buffer Keep { uint keep[]; };
layout(std430, binding = 3) readonly buffer NewCount { uint new_count[]; };  // [count_slot]: fuse_append's
layout(push_constant) uniform Push { FuseParams p; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  // The map after fuse_append (p.surfels: before it); the dispatch may cover more (the largest
  // size it can have reached, when the CPU recorded cleanup without reading the count first),
  // and those entries are not kept.
  uint n = min(p.capacity, p.surfels + new_count[p.count_slot]);
  if (i >= p.capacity) return;
  if (i >= n) {
    keep[i] = 0u;
    return;
  }
  Surfel s = fetchSurfel(surfels, i);
  float conf = unpackHalf2x16(s.conf_radius).x;
  bool stable = conf >= p.conf_threshold;
  bool remove = !stable && p.time - s.last_seen > p.unstable_window;
  if (!stable && !remove) {
    // T_world_camera^-1: R^T (x - t).
    vec3 d = vec3(s.x, s.y, s.z) - vec3(p.T_world_camera[9], p.T_world_camera[10], p.T_world_camera[11]);
    vec3 c = vec3(dot(vec3(p.T_world_camera[0], p.T_world_camera[1], p.T_world_camera[2]), d),
                  dot(vec3(p.T_world_camera[3], p.T_world_camera[4], p.T_world_camera[5]), d),
                  dot(vec3(p.T_world_camera[6], p.T_world_camera[7], p.T_world_camera[8]), d));
    if (c.z > 0.0) {
      int u = int(round(p.fx * c.x / c.z + p.cx)), v = int(round(p.fy * c.y / c.z + p.cy));
      if (u >= 0 && v >= 0 && u < int(p.width) && v < int(p.height)) {
        float m = texelFetch(raw_depth, int(uint(v) * p.width + uint(u))).x;
        remove = m > 0.0 && c.z < m - p.depth_window && s.last_seen != p.time;
      }
    }
  }
  keep[i] = remove ? 0u : 1u;
}
