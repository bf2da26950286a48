// Accumulating Gauss-Newton terms and summing them over a workgroup (ElasticFusion's ICP/RGB
// reductions, Whelan et al. IJRR'16 Sec. 4). Shared by reduce.comp (rows from a buffer) and
// track_terms.comp (terms computed in place). Needs the subgroup extensions and
// `shared float partial[64][VKL_REDUCE_VALUES]` declared by the including shader, and
// GL_EXT_control_flow_attributes.

// Running sums of w J J^T, w J r, w r^2 and counts, with J = (j0 (translation), j1 (rotation)).
// Held as whole 3x3 blocks and vectors rather than a float[31]: lavapipe keeps a local array
// that large in memory and gathers/scatters it per SIMD lane, which made a reduction 3-4x
// slower; vectors stay in registers. Only the upper triangle is summed: the symmetric blocks
// j0 j0^T and j1 j1^T as diagonal and off-diagonal (xy, xz, yz) vectors, and j0 j1^T whole.
struct Terms {
  vec3 Ad, Ao;  // sum w j0 j0^T: diagonal, off-diagonal
  mat3 B;       // sum w j0 j1^T
  vec3 Cd, Co;  // sum w j1 j1^T: diagonal, off-diagonal
  vec3 b0;  // sum w j0 r
  vec3 b1;  // sum w j1 r
  vec4 e;   // primary term: sum w r^2, count; secondary term: sum w r^2, count
};

Terms zeroTerms() { return Terms(vec3(0.0), vec3(0.0), mat3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec4(0.0)); }

// Adds one row (w = 0 adds nothing, and is not counted); `secondary` books its residual and
// count in the second pair of e.
void accumulateTerm(inout Terms t, vec3 j0, vec3 j1, float r, float w, bool secondary) {
  vec3 wj0 = w * j0, wj1 = w * j1;
  t.Ad += j0 * wj0;
  t.Ao += j0.xxy * wj0.yzz;
  t.B += outerProduct(wj0, j1);  // column-major: B[c][r] = w j0[r] j1[c]
  t.Cd += j1 * wj1;
  t.Co += j1.xxy * wj1.yzz;
  t.b0 += r * wj0;
  t.b1 += r * wj1;
  float counted = w > 0.0 ? 1.0 : 0.0;
  t.e += secondary ? vec4(0.0, 0.0, w * r * r, counted) : vec4(w * r * r, counted, 0.0, 0.0);
}

// Entry (r, c), r <= c, of the upper triangle of J^T J.
float jtjEntry(Terms t, int r, int c) {
  if (r < 3 && c >= 3) return t.B[c - 3][r];
  vec3 d = c < 3 ? t.Ad : t.Cd, o = c < 3 ? t.Ao : t.Co;
  int i = r % 3, j = c % 3;  // i <= j
  return i == j ? d[i] : o[i + j - 1];  // (0,1) -> xy, (0,2) -> xz, (1,2) -> yz
}

// Sums the packed values over the workgroup; invocations 0..VKL_REDUCE_VALUES-1 return the totals.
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

// The packed system: the upper triangle of J^T J row-major (21), J^T r (6), then e (27-30).
float workgroupTotal(Terms t) {
  float acc[VKL_REDUCE_VALUES];
  [[unroll]] for (int r = 0; r < 6; ++r)
    [[unroll]] for (int c = r; c < 6; ++c) acc[r * 6 - (r * (r - 1)) / 2 + (c - r)] = jtjEntry(t, r, c);
  [[unroll]] for (int k = 0; k < 3; ++k) acc[21 + k] = t.b0[k], acc[24 + k] = t.b1[k];
  [[unroll]] for (int k = 0; k < 4; ++k) acc[27 + k] = t.e[k];
  return workgroupTotal(acc);
}
