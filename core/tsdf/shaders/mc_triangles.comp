#version 460
// Marching cubes, triangles: each voxel is the lowest corner of a cube; when all eight corners
// are observed, the sign pattern picks the case (McTable, core/tsdf/mc_table.h) and its
// triangles take the vertices of the edges from mc_vertices.comp, owned by the cube's corners
// (some in the +x/+y/+z neighbour blocks).
#extension GL_GOOGLE_include_directive : require
#include "core/tsdf/layout.h"
#include "tsdf_common.glsl"

// A workgroup takes BLOCKS blocks (tsdf_integrate.comp says why), its size at least 8.
layout(local_size_x_id = VKL_SPEC_WORKGROUP_X) in;
layout(constant_id = VKL_SPEC_TSDF_BLOCKS) const uint BLOCKS = 1u;
layout(std430, binding = 0) readonly buffer Volume { VolumeParams vol; };
layout(std430, binding = 1) readonly buffer Slots { HashSlot slots[]; };
layout(std430, binding = 2) readonly buffer Keys { uint block_keys[]; };
// Gathers at per-invocation indices read texels (fetchVoxel says why).
layout(binding = 3) uniform usamplerBuffer voxels;
layout(binding = 4) uniform usamplerBuffer edge_vertex;
layout(binding = 5) uniform usamplerBuffer mc_table;  // McTable::cases (int32, read as uint)
layout(std430, binding = 6) writeonly buffer Triangles { uint triangles[]; };  // 3 vertex indices each
layout(std430, binding = 7) buffer Counters { uint counters[]; };
layout(std430, binding = 8) readonly buffer HasVertex { uint block_has_vertex[]; };  // mc_vertices.comp's
layout(push_constant) uniform Push { ExtractParams p; };

#include "tsdf_lookup.glsl"

shared uint neighbour[BLOCKS * 8u];  // each block's, by offset bits (x | y << 1 | z << 2): the block itself at 0

ivec3 cornerOffset(int c) { return ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1); }
int edgeStart(int e) {
  int axis = e / 4, a = e % 4 & 1, c = (e % 4) >> 1;
  if (axis == 0) return (a << 1) | (c << 2);
  if (axis == 1) return a | (c << 2);
  return a | (c << 1);
}

// The block and voxel of the voxel at v + offset (offset in {0,1}^3), VKL_TSDF_EMPTY: unallocated.
uvec2 voxelAt(uint nbase, ivec3 v, ivec3 offset) {
  ivec3 n = v + offset;
  ivec3 over = ivec3(greaterThanEqual(n, ivec3(VKL_TSDF_BLOCK_SIDE)));
  uint nb = neighbour[nbase + uint(over.x | (over.y << 1) | (over.z << 2))];
  n -= over * int(VKL_TSDF_BLOCK_SIDE);
  return uvec2(nb, uint(n.x + 8 * (n.y + 8 * n.z)));
}

// The triangles of the cube at voxel v (thresholds as arguments: mc_vertices.comp says why).
void emitCube(uint nbase, ivec3 v, float min_frames, float min_noise_weight) {
  int cube = 0;
  for (int c = 0; c < 8; ++c) {
    uvec2 at = voxelAt(nbase, v, cornerOffset(c));
    if (at.x == VKL_TSDF_EMPTY) return;
    Voxel x = fetchVoxel(voxels, at.x * VKL_TSDF_BLOCK_VOXELS + at.y);
    if (!observedVoxel(x, min_frames, min_noise_weight)) return;
    if (x.tsdf < 0.0) cube |= 1 << c;
  }
  int base = cube * int(1u + 3u * p.max_triangles_case);
  uint n = uint(texelFetch(mc_table, base).x);
  if (n == 0u) return;
  uint first = atomicAdd(counters[VKL_TSDF_TRIANGLES], n);
  for (uint t = 0u; t < n && first + t < p.triangle_capacity; ++t) {
    for (int k = 0; k < 3; ++k) {
      int e = int(texelFetch(mc_table, base + 1 + 3 * int(t) + k).x);
      uvec2 at = voxelAt(nbase, v, cornerOffset(edgeStart(e)));
      triangles[3u * (first + t) + uint(k)] =
          texelFetch(edge_vertex, int((at.x * VKL_TSDF_BLOCK_VOXELS + at.y) * 3u + uint(e / 4))).x;
    }
  }
}

// A cube's edges belong to its corners' blocks: where none of them owns a vertex, the block has
// no triangle (most blocks of a room).
bool anyVertex(uint nbase) {
  bool any = false;
  for (uint c = 0u; c < 8u; ++c) {
    uint nb = neighbour[nbase + c];
    any = any || (nb != VKL_TSDF_EMPTY && block_has_vertex[nb] != 0u);
  }
  return any;
}

void main() {
  uint b0 = BLOCKS * (gl_WorkGroupID.x + VKL_TSDF_GROUPS_X * gl_WorkGroupID.y);
  uint count = min(BLOCKS, p.blocks - min(b0, p.blocks));  // the same for the whole workgroup
  if (count == 0u) return;
  uint local = gl_LocalInvocationIndex;
  for (uint j = local; j < 8u * count; j += gl_WorkGroupSize.x) {
    uint b = b0 + j / 8u, c = j % 8u;
    neighbour[j] = c == 0u ? b : lookupBlock(blockKey(blockOfKey(block_keys[b]) + cornerOffset(int(c))), vol.hash_mask);
  }
  barrier();
  float min_frames = vol.min_weight, min_noise_weight = vol.min_noise_weight;
  for (uint b = 0u; b < count; ++b) {
    if (!anyVertex(8u * b)) continue;
    for (uint k = local; k < VKL_TSDF_BLOCK_VOXELS; k += gl_WorkGroupSize.x)
      emitCube(8u * b, ivec3(k & 7u, (k >> 3) & 7u, k >> 6), min_frames, min_noise_weight);
  }
}
