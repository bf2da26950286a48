// Row r of block b as mc_rows.comp wrote it, 0 (nothing observed) for an unallocated block; the
// including shader declares `rows` (usamplerBuffer).
uint rowOf(uint b, uint r) { return b == VKL_TSDF_EMPTY ? 0u : texelFetch(rows, int(b * VKL_TSDF_BLOCK_ROWS + r)).x; }
