#version 460
// Marching cubes, triangles: each voxel is the lowest corner of a cube; when all eight corners
// are observed, the sign pattern picks the case (McTable, core/tsdf/mc_table.h) and its
// triangles take the vertices of the edges from mc_vertices.comp, owned by the cube's corners
// (some in the +x/+y/+z neighbour blocks). An invocation takes the row of 8 cubes along x whose
// lowest corners are a row of voxels: the row words of mc_rows.comp give the row's complete cubes
// with both signs at once, and only those read the table and write.
#extension GL_GOOGLE_include_directive : require
#include "core/tsdf/layout.h"
#include "tsdf_common.glsl"

// A workgroup takes BLOCKS blocks, an invocation a row at a time (mc_rows.comp).
layout(local_size_x_id = VKL_SPEC_WORKGROUP_X) in;
layout(constant_id = VKL_SPEC_TSDF_BLOCKS) const uint BLOCKS = 1u;
layout(std430, binding = 0) readonly buffer Volume { VolumeParams vol; };
layout(std430, binding = 1) readonly buffer Slots { HashSlot slots[]; };
layout(std430, binding = 2) readonly buffer Keys { uint block_keys[]; };
// Gathers at per-invocation indices read texels (fetchVoxel says why).
layout(binding = 3) uniform usamplerBuffer rows;  // mc_rows.comp's
layout(binding = 4) uniform usamplerBuffer edge_vertex;
layout(binding = 5) uniform usamplerBuffer mc_table;  // McTable::cases (int32, read as uint)
layout(std430, binding = 6) writeonly buffer Triangles { uint triangles[]; };  // 3 vertex indices each
layout(std430, binding = 7) buffer Counters { uint counters[]; };
layout(std430, binding = 8) readonly buffer HasVertex { uint block_has_vertex[]; };  // mc_vertices.comp's
layout(push_constant) uniform Push { ExtractParams p; };

#include "mc_common.glsl"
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

// The triangles of the cube at voxel v whose corners' signs are `cube` (bit c: corner c
// negative), from triangle `first` on; returns the next.
uint emitCube(uint nbase, ivec3 v, int cube, uint first) {
  int base = cube * int(1u + 3u * p.max_triangles_case);
  uint n = uint(texelFetch(mc_table, base).x);
  for (uint t = 0u; t < n && first + t < p.triangle_capacity; ++t) {
    for (int k = 0; k < 3; ++k) {
      int e = int(texelFetch(mc_table, base + 1 + 3 * int(t) + k).x);
      uvec2 at = voxelAt(nbase, v, cornerOffset(edgeStart(e)));
      triangles[3u * (first + t) + uint(k)] =
          texelFetch(edge_vertex, int((at.x * VKL_TSDF_BLOCK_VOXELS + at.y) * 3u + uint(e / 4))).x;
    }
  }
  return first + n;
}

// The row (y + dy, z + dz) of the cubes' corners, dy and dz in {0, 1}, as 9 bits per byte of a row
// word: bits 0-7 from the row in its block, bit 8 (bit 0 of the +x neighbour's row) the corner
// past the last cube. Observed bits in 0-8, negative ones in 16-24.
uint cornerRow(uint nbase, uint y, uint z, uint dy, uint dz) {
  uint yy = y + dy, zz = z + dz;
  uint at = (yy >> 3) << 1 | (zz >> 3) << 2, r = (yy & 7u) + 8u * (zz & 7u);
  uint row = rowOf(neighbour[nbase + at], r), next = rowOf(neighbour[nbase + (at | 1u)], r);
  uint obs = (row & 0xffu) | (next & 1u) << 8;
  uint neg = (row >> VKL_TSDF_ROW_NEGATIVE_SHIFT & 0xffu) | (next >> VKL_TSDF_ROW_NEGATIVE_SHIFT & 1u) << 8;
  return obs | neg << 16;
}

// The case of cube x of a row (bit c: corner c = (dx, dy, dz) negative) from its corner rows.
int cubeCase(uint c00, uint c10, uint c01, uint c11, uint x) {
  uint s = 16u + x;
  return int((c00 >> s & 3u) | (c10 >> s & 3u) << 2 | (c01 >> s & 3u) << 4 | (c11 >> s & 3u) << 6);
}

// The triangles of the row of cubes r of the block at nbase.
void emitRow(uint nbase, uint r) {
  uint y = r & 7u, z = r >> 3;
  uint c00 = cornerRow(nbase, y, z, 0u, 0u), c10 = cornerRow(nbase, y, z, 1u, 0u);
  uint c01 = cornerRow(nbase, y, z, 0u, 1u), c11 = cornerRow(nbase, y, z, 1u, 1u);
  // Per cube x: its corners x and x + 1 of the four rows, all observed, some but not all negative.
  uint all = c00 & c10 & c01 & c11, any = c00 | c10 | c01 | c11;
  all &= all >> 1, any |= any >> 1;
  uint cubes = all & (any >> 16) & ~(all >> 16) & 0xffu;
  int stride = int(1u + 3u * p.max_triangles_case);  // a case's entries in the table
  uint n = 0u;
  for (uint m = cubes; m != 0u; m &= m - 1u)
    n += uint(texelFetch(mc_table, cubeCase(c00, c10, c01, c11, uint(findLSB(m))) * stride).x);
  uint first = appendIndex(VKL_TSDF_TRIANGLES, n);
  for (; cubes != 0u; cubes &= cubes - 1u) {
    uint x = uint(findLSB(cubes));
    first = emitCube(nbase, ivec3(x, y, z), cubeCase(c00, c10, c01, c11, x), first);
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
  for (uint b = 0u; b < count; ++b) {
    if (!anyVertex(8u * b)) continue;
    for (uint r = local; r < VKL_TSDF_BLOCK_ROWS; r += gl_WorkGroupSize.x) emitRow(8u * b, r);
  }
}
