#version 460
// Marching cubes, vertices (Lorensen & Cline 1987): each voxel owns the three edges to its +x,
// +y and +z neighbours and places a vertex where the TSDF changes sign along one, both ends
// observed (observedVoxel), by linear interpolation of the distance (and the colour). The vertex
// index is kept per owned edge, so the triangles of the cubes sharing an edge share its vertex.
// An invocation takes a row of 8 voxels: the row words of mc_rows.comp give the row's edges with
// a sign change at once, and only those read voxels and write (most rows of a room have none; on
// CPU devices each load or store at a per-invocation index is a loop over the SIMD lanes).
#extension GL_GOOGLE_include_directive : require
#include "core/tsdf/layout.h"
#include "tsdf_common.glsl"

// A workgroup takes BLOCKS blocks, an invocation a row at a time (mc_rows.comp).
layout(local_size_x_id = VKL_SPEC_WORKGROUP_X) in;
layout(constant_id = VKL_SPEC_TSDF_BLOCKS) const uint BLOCKS = 1u;
layout(std430, binding = 0) readonly buffer Volume { VolumeParams vol; };
layout(std430, binding = 1) readonly buffer Slots { HashSlot slots[]; };
layout(std430, binding = 2) readonly buffer Keys { uint block_keys[]; };
layout(binding = 3) uniform usamplerBuffer voxels;  // the pool as texels (fetchVoxel)
layout(binding = 4) uniform usamplerBuffer rows;    // mc_rows.comp's
// Per block voxel and axis: the vertex on the edge (written only where there is one).
layout(std430, binding = 5) writeonly buffer EdgeVertices { uint edge_vertex[]; };
layout(std430, binding = 6) writeonly buffer Vertices { MeshVertex vertices[]; };
layout(std430, binding = 7) buffer Counters { uint counters[]; };
layout(std430, binding = 8) writeonly buffer HasVertex { uint block_has_vertex[]; };  // per block: 1 when it owns a vertex
layout(push_constant) uniform Push { ExtractParams p; };

#include "mc_common.glsl"
#include "tsdf_lookup.glsl"

shared uint neighbour[BLOCKS * 3u];  // each block's neighbours at +x, +y, +z
shared uint owns_vertex[BLOCKS];
VoxelCodec codec;  // read once per invocation (tsdf_integrate.comp says why)

// The bits x of `row` whose edge to the same bit of `next` (the voxels one step along the axis)
// has both ends observed and changes sign.
uint signChanges(uint row, uint next) {
  return row & next & ((row ^ next) >> VKL_TSDF_ROW_NEGATIVE_SHIFT) & 0xffu;
}

// Vertex k, on the edge from voxel `local` of block b along `axis` to voxel `n` of block nb.
void emitVertex(uint b, ivec3 block, uint local, uint axis, uint nb, uint n, float voxel_m, uint k) {
  uint i = b * VKL_TSDF_BLOCK_VOXELS + local;
  VoxelValue a = fetchVoxel(voxels, i, codec), o = fetchVoxel(voxels, nb * VKL_TSDF_BLOCK_VOXELS + n, codec);
  float t = a.tsdf / (a.tsdf - o.tsdf);
  vec3 g = vec3(block * int(VKL_TSDF_BLOCK_SIDE) + ivec3(local & 7u, (local >> 3) & 7u, local >> 6));
  g[axis] += t;
  vec3 q = g * voxel_m;
  if (k < p.vertex_capacity)
    vertices[k] = MeshVertex(q.x, q.y, q.z, packRgb8(mix(unpackRgb8(a.color), unpackRgb8(o.color), t)));
  edge_vertex[i * 3u + axis] = k < p.vertex_capacity ? k : VKL_TSDF_EMPTY;
}

// The vertices on the edges block b owns; true when there is one.
bool blockVertices(uint b, uint nbase, float voxel_m) {
  ivec3 block = blockOfKey(block_keys[b]);
  uint nx = neighbour[nbase], ny = neighbour[nbase + 1u], nz = neighbour[nbase + 2u];
  bool owns = false;
  for (uint r = gl_LocalInvocationIndex; r < VKL_TSDF_BLOCK_ROWS; r += gl_WorkGroupSize.x) {
    uint row = rowOf(b, r);
    if ((row & 0xffu) == 0u) continue;  // no voxel of the row observed
    uint y = r & 7u, z = r >> 3;
    // Voxel x + 1 of the row, the last from the first of the +x neighbour's row.
    uint mx = signChanges(row, ((row >> 1) & 0x7f7fu) | ((rowOf(nx, r) & 0x0101u) << 7));
    uint my = signChanges(row, y < 7u ? rowOf(b, r + 1u) : rowOf(ny, r - 7u));
    uint mz = signChanges(row, z < 7u ? rowOf(b, r + 8u) : rowOf(nz, r - 56u));
    owns = owns || (mx | my | mz) != 0u;
    uint k = appendIndex(VKL_TSDF_VERTICES, bitCount(mx) + bitCount(my) + bitCount(mz));
    for (; mx != 0u; mx &= mx - 1u) {
      uint x = uint(findLSB(mx)), local = 8u * r + x;
      if (x < 7u) emitVertex(b, block, local, 0u, b, local + 1u, voxel_m, k++);
      else emitVertex(b, block, local, 0u, nx, 8u * r, voxel_m, k++);
    }
    for (; my != 0u; my &= my - 1u) {
      uint x = uint(findLSB(my)), local = 8u * r + x;
      if (y < 7u) emitVertex(b, block, local, 1u, b, local + 8u, voxel_m, k++);
      else emitVertex(b, block, local, 1u, ny, 8u * (r - 7u) + x, voxel_m, k++);
    }
    for (; mz != 0u; mz &= mz - 1u) {
      uint x = uint(findLSB(mz)), local = 8u * r + x;
      if (z < 7u) emitVertex(b, block, local, 2u, b, local + 64u, voxel_m, k++);
      else emitVertex(b, block, local, 2u, nz, 8u * (r - 56u) + x, voxel_m, k++);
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
  if (local < count) owns_vertex[local] = 0u;
  barrier();
  float voxel_m = vol.voxel_m;  // read once (tsdf_integrate.comp says why)
  codec = codecOf(vol);
  for (uint k = 0u; k < count; ++k)
    if (blockVertices(b0 + k, 3u * k, voxel_m)) atomicOr(owns_vertex[k], 1u);
  barrier();
  if (local < count) block_has_vertex[b0 + local] = owns_vertex[local];
}
