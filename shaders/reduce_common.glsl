// Accumulating Gauss-Newton terms and summing them over a workgroup (ElasticFusion's ICP/RGB
// reductions, Whelan et al. IJRR'16 Sec. 4). Shared by reduce.comp (rows from a buffer) and
// track_terms.comp (terms computed in place). Needs the subgroup extensions and
// `shared float partial[64][VKL_REDUCE_VALUES]` declared by the including shader, and
// GL_EXT_control_flow_attributes.

// acc += w J J^T (upper triangle, row-major), w J r, and the term's residual and count
// (slots 27/28 for the primary term, 29/30 for the secondary one).
void accumulateTerm(inout float acc[VKL_REDUCE_VALUES], float J[6], float r, float w, int slot) {
  // Unrolled so every index is a constant: acc stays in registers (lavapipe would otherwise
  // keep it in memory and scatter per SIMD lane).
  [[unroll]] for (int a = 0; a < 6; ++a)
    [[unroll]] for (int b = a; b < 6; ++b) acc[a * 6 - (a * (a - 1)) / 2 + (b - a)] += w * J[a] * J[b];
  [[unroll]] for (int a = 0; a < 6; ++a) acc[21 + a] += w * J[a] * r;
  acc[slot] += w * r * r;
  acc[slot + 1] += 1.0;
}

// Sums acc over the workgroup; invocations 0..VKL_REDUCE_VALUES-1 return the totals.
float workgroupTotal(float acc[VKL_REDUCE_VALUES]) {
  [[unroll]] for (int k = 0; k < VKL_REDUCE_VALUES; ++k) {
    float s = subgroupAdd(acc[k]);
    if (subgroupElect()) partial[gl_SubgroupID][k] = s;
  }
  barrier();
  uint t = gl_LocalInvocationID.x;
  float s = 0.0;
  if (t < VKL_REDUCE_VALUES)
    for (uint g = 0; g < gl_NumSubgroups; ++g) s += partial[g][t];
  return s;
}
