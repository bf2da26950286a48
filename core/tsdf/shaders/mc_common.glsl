// Shared by mc_vertices.comp and mc_triangles.comp, which declare `rows` (usamplerBuffer,
// mc_rows.comp's) and `counters`.
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_ballot : require

// Row r of block b, 0 (nothing observed) for an unallocated block.
uint rowOf(uint b, uint r) { return b == VKL_TSDF_EMPTY ? 0u : texelFetch(rows, int(b * VKL_TSDF_BLOCK_ROWS + r)).x; }

// The first of n consecutive output indices of counters[counter] for this invocation: one atomic
// per subgroup, as an atomic at a per-invocation index is a loop over the SIMD lanes on CPU devices.
uint appendIndex(uint counter, uint n) {
  uint total = subgroupAdd(n), before = subgroupExclusiveAdd(n), first = 0u;
  if (subgroupElect() && total > 0u) first = atomicAdd(counters[counter], total);
  return subgroupBroadcastFirst(first) + before;
}
