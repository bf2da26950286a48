#version 460
// Loop closure: the deformation graph's nodes sampled from the map on the GPU, so that an event
// reads back 256 nodes instead of the whole map. Node k is the surfel of rank ranks[k] in the
// map ordered by (creation time, x, y, z), so the graph depends on when and where surfels were
// created, not on where they sit in the buffer (appends within a frame come in any order).
// The map is kept in creation order (compaction is stable), so the rank's creation time is the
// buffer's at that index; within the run of surfels created at that time the rank's position is
// found by a radix select on the coordinates' order-preserving bits, 8 bits a pass (x, then y,
// then z), stopping once one surfel is left. One workgroup per node. CPU reference:
// sampleNodesReference (tests/fusion/loop/graph_reference.h).
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"

layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer Surfels { Surfel surfels[]; };
layout(std430, binding = 1) readonly buffer Ranks { uint ranks[]; };
layout(std430, binding = 2) writeonly buffer Nodes { NodePoint nodes[]; };
layout(push_constant) uniform Push { NodeSampleParams p; };

shared uint hist[256];
shared uint s_first, s_last, s_remaining, s_left, s_found;
shared uint s_prefix[3];

// A float's bits as an unsigned integer in the same order as the floats (-0 before +0).
uint orderedBits(float f) {
  uint u = floatBitsToUint(f);
  return (u & 0x80000000u) != 0u ? ~u : u | 0x80000000u;
}

uvec3 keyOf(uint i) { return uvec3(orderedBits(surfels[i].x), orderedBits(surfels[i].y), orderedBits(surfels[i].z)); }

void main() {
  uint k = gl_WorkGroupID.x, lid = gl_LocalInvocationID.x;
  if (k >= p.nodes) return;
  uint rank = ranks[k];
  uint t = surfels[rank].init_time;
  if (lid == 0u) {
    // The run of surfels created at t: [lower bound, upper bound) of t in the time-ordered map.
    uint lo = 0u, hi = rank;
    while (lo < hi) {
      uint mid = (lo + hi) / 2u;
      if (surfels[mid].init_time < t) lo = mid + 1u; else hi = mid;
    }
    s_first = lo;
    lo = rank + 1u, hi = p.surfels;
    while (lo < hi) {
      uint mid = (lo + hi) / 2u;
      if (surfels[mid].init_time <= t) lo = mid + 1u; else hi = mid;
    }
    s_last = lo;
    s_remaining = rank - s_first;  // the rank's position within the run
    s_prefix[0] = 0u, s_prefix[1] = 0u, s_prefix[2] = 0u;
    s_left = s_last - s_first;
    s_found = 0xffffffffu;
  }
  barrier();
  uint first = s_first, last = s_last;
  uvec3 mask = uvec3(0u);  // the key bits chosen so far
  for (uint d = 0u; d < 12u && s_left > 1u; ++d) {
    hist[lid] = 0u;
    barrier();
    uint c = d / 4u, shift = 24u - 8u * (d % 4u);
    uvec3 prefix = uvec3(s_prefix[0], s_prefix[1], s_prefix[2]);
    for (uint i = first + lid; i < last; i += 256u) {
      uvec3 key = keyOf(i);
      if ((key & mask) == prefix) atomicAdd(hist[(key[c] >> shift) & 255u], 1u);
    }
    barrier();
    if (lid == 0u) {
      uint r = s_remaining, b = 0u;
      while (b < 255u && hist[b] <= r) r -= hist[b++];
      s_remaining = r;
      s_prefix[c] |= b << shift;
      s_left = hist[b];
    }
    mask[c] |= 255u << shift;
    barrier();
  }
  // The surfel with the chosen key (several only when their positions are equal: the same node).
  uvec3 prefix = uvec3(s_prefix[0], s_prefix[1], s_prefix[2]);
  for (uint i = first + lid; i < last; i += 256u)
    if ((keyOf(i) & mask) == prefix) atomicMin(s_found, i);
  barrier();
  if (lid == 0u) {
    uint i = s_found < p.surfels ? s_found : rank;
    nodes[k] = NodePoint(surfels[i].x, surfels[i].y, surfels[i].z, t);
  }
}
