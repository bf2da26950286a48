#version 460
// Marching cubes, vertices (Lorensen & Cline 1987): each voxel owns the three edges to its +x,
// +y and +z neighbours and places a vertex where the TSDF changes sign along one, both ends
// observed (observedVoxel), by linear interpolation of the distance (and the colour). The vertex index is kept
// per owned edge, so the triangles of the cubes sharing an edge share its vertex. Only edges with
// a vertex are written: those are the only ones mc_triangles.comp reads (same signs, same
// thresholds), and on CPU devices each store at a per-invocation index is a loop over the lanes.
#extension GL_GOOGLE_include_directive : require
#include "core/tsdf/layout.h"
#include "tsdf_common.glsl"

// A workgroup takes BLOCKS blocks (tsdf_integrate.comp says why: one on a GPU, 8 on a CPU device).
layout(local_size_x_id = VKL_SPEC_WORKGROUP_X) in;
layout(constant_id = VKL_SPEC_TSDF_BLOCKS) const uint BLOCKS = 1u;
layout(std430, binding = 0) readonly buffer Volume { VolumeParams vol; };
layout(std430, binding = 1) readonly buffer Slots { HashSlot slots[]; };
layout(std430, binding = 2) readonly buffer Keys { uint block_keys[]; };
layout(binding = 3) uniform usamplerBuffer voxels;  // the pool as texels (fetchVoxel)
layout(std430, binding = 4) writeonly buffer EdgeVertices { uint edge_vertex[]; };  // per block voxel and axis
layout(std430, binding = 5) writeonly buffer Vertices { MeshVertex vertices[]; };
layout(std430, binding = 6) buffer Counters { uint counters[]; };
layout(std430, binding = 7) writeonly buffer HasVertex { uint block_has_vertex[]; };  // per block: 1 when it owns a vertex
layout(push_constant) uniform Push { ExtractParams p; };

#include "tsdf_lookup.glsl"

shared uint neighbour[BLOCKS * 3u];  // each block's neighbours at +x, +y, +z
shared uint signs[BLOCKS];           // bit 0: a negative distance in the block or its +x/+y/+z faces, bit 1: a positive one
shared uint owns_vertex[BLOCKS];

// The sign bit of a voxel (1: negative, 2: positive) when its weight reaches the noise threshold
// and is not 0 (a part of observedVoxel that needs two of its three texels: a voxel of weight 0
// was seen in no frame, and --min-weight is at least one), else 0.
uint signOf(uint block, uint voxel, float min_noise_weight) {
  int t = int(3u * (block * VKL_TSDF_BLOCK_VOXELS + voxel));
  if (uintBitsToFloat(texelFetch(voxels, t + 1).x) < max(min_noise_weight, 1e-30)) return 0u;
  return uintBitsToFloat(texelFetch(voxels, t).x) < 0.0 ? 1u : 2u;
}

// Bits of signOf over the block's voxels and the first layer of its +x/+y/+z neighbours.
uint signsAround(uint b, uint nbase, uint first, float min_noise_weight) {
  uint seen = 0u;
  for (uint local = first; local < VKL_TSDF_BLOCK_VOXELS; local += gl_WorkGroupSize.x)
    seen |= signOf(b, local, min_noise_weight);
  for (uint k = first; k < 3u * 64u; k += gl_WorkGroupSize.x) {
    uint axis = k / 64u, nb = neighbour[nbase + axis];
    if (nb == VKL_TSDF_EMPTY) continue;
    uvec2 j = uvec2(k % 8u, (k / 8u) % 8u);  // the face's two other coordinates
    uvec3 n = axis == 0u ? uvec3(0u, j) : axis == 1u ? uvec3(j.x, 0u, j.y) : uvec3(j, 0u);
    seen |= signOf(nb, n.x + 8u * (n.y + 8u * n.z), min_noise_weight);
  }
  return seen;
}

// The vertices on the edges block b owns; true when there is one.
bool blockVertices(uint b, uint nbase, uint first, float min_frames, float min_noise_weight, float voxel_m) {
  ivec3 block = blockOfKey(block_keys[b]);
  bool owns = false;
  for (uint local = first; local < VKL_TSDF_BLOCK_VOXELS; local += gl_WorkGroupSize.x) {
    ivec3 v = ivec3(local & 7u, (local >> 3) & 7u, local >> 6);
    uint i = b * VKL_TSDF_BLOCK_VOXELS + local;
    Voxel a = fetchVoxel(voxels, i);
    for (int axis = 0; axis < 3; ++axis) {
      ivec3 n = v;
      n[axis] += 1;
      uint nb = b;
      if (n[axis] == int(VKL_TSDF_BLOCK_SIDE)) {
        n[axis] = 0;
        nb = neighbour[nbase + uint(axis)];
      }
      if (observedVoxel(a, min_frames, min_noise_weight) && nb != VKL_TSDF_EMPTY) {
        Voxel o = fetchVoxel(voxels, nb * VKL_TSDF_BLOCK_VOXELS + uint(n.x + 8 * (n.y + 8 * n.z)));
        if (observedVoxel(o, min_frames, min_noise_weight) && (a.tsdf < 0.0) != (o.tsdf < 0.0)) {
          float t = a.tsdf / (a.tsdf - o.tsdf);
          vec3 g = vec3(block * int(VKL_TSDF_BLOCK_SIDE) + v);
          g[axis] += t;
          vec3 q = g * voxel_m;
          uint k = atomicAdd(counters[VKL_TSDF_VERTICES], 1u);
          if (k < p.vertex_capacity)
            vertices[k] = MeshVertex(q.x, q.y, q.z, packRgb8(mix(unpackRgb8(a.color), unpackRgb8(o.color), t)));
          edge_vertex[i * 3u + uint(axis)] = k < p.vertex_capacity ? k : VKL_TSDF_EMPTY;
          owns = true;
        }
      }
    }
  }
  return owns;
}

void main() {
  uint b0 = BLOCKS * (gl_WorkGroupID.x + VKL_TSDF_GROUPS_X * gl_WorkGroupID.y);
  uint count = min(BLOCKS, p.blocks - min(b0, p.blocks));  // the same for the whole workgroup
  if (count == 0u) return;
  uint local = gl_LocalInvocationIndex;
  for (uint j = local; j < 3u * count; j += gl_WorkGroupSize.x) {
    ivec3 d = ivec3(0);
    d[j % 3u] = 1;
    neighbour[j] = lookupBlock(blockKey(blockOfKey(block_keys[b0 + j / 3u]) + d), vol.hash_mask);
  }
  if (local < count) signs[local] = 0u, owns_vertex[local] = 0u;
  barrier();
  // The thresholds read once: on CPU devices each storage-buffer load is a loop over the SIMD
  // lanes (tsdf_integrate.comp).
  float min_frames = vol.min_weight, min_noise_weight = vol.min_noise_weight, voxel_m = vol.voxel_m;
  // A vertex needs a sign change between weighed voxels along an edge the block owns: two texels
  // a voxel show whether there can be one, and most blocks of a room (free space, behind
  // surfaces, seen too little) have none.
  for (uint k = 0u; k < count; ++k) atomicOr(signs[k], signsAround(b0 + k, 3u * k, local, min_noise_weight));
  barrier();
  for (uint k = 0u; k < count; ++k)
    if (signs[k] == 3u && blockVertices(b0 + k, 3u * k, local, min_frames, min_noise_weight, voxel_m))
      atomicOr(owns_vertex[k], 1u);
  barrier();
  if (local < count) block_has_vertex[b0 + local] = owns_vertex[local];
}
