#version 460
// Parallel reduction of per-pixel Gauss-Newton terms into the 6x6 normal equations
// (ElasticFusion's ICP/RGB reductions, Whelan et al. IJRR'16 Sec. 4): for every row with
// weight w > 0, sums w J J^T (upper triangle, row-major, 21), w J r (6), w r^2 and the count
// (reduce_common.glsl).
// Pass 0 (VARIANT 0): rows -> one partial per workgroup, grid-stride over the rows.
// Pass 1 (VARIANT 1): partials -> final, one workgroup. Fixed group count keeps the summation
// order, and therefore the result, reproducible run to run.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_EXT_control_flow_attributes : require
#include "core/kernels/layout.h"

layout(local_size_x_id = VKL_SPEC_WORKGROUP_X) in;
layout(constant_id = VKL_SPEC_VARIANT) const uint VARIANT = 0;
layout(binding = 0) uniform samplerBuffer data_in;
layout(std430, binding = 1) writeonly buffer Output { float data_out[]; };
layout(push_constant) uniform Push { ReduceParams p; };

shared float partial[64][VKL_REDUCE_VALUES];
#include "reduce_common.glsl"

void main() {
  float s;
  if (VARIANT == 0) {
    Terms t = zeroTerms();
    uint stride = p.groups * gl_WorkGroupSize.x;
    for (uint i = gl_GlobalInvocationID.x; i < p.count; i += stride) {
      uint base = i * VKL_ROW_FLOATS;
      float w = texelFetch(data_in, int(base + 7)).x;
      vec3 j0 = vec3(texelFetch(data_in, int(base)).x, texelFetch(data_in, int(base + 1)).x, texelFetch(data_in, int(base + 2)).x);
      vec3 j1 = vec3(texelFetch(data_in, int(base + 3)).x, texelFetch(data_in, int(base + 4)).x, texelFetch(data_in, int(base + 5)).x);
      float r = texelFetch(data_in, int(base + 6)).x;
      // A row without data (w <= 0; its other values may be anything) adds zeros: accumulated
      // rather than skipped, since lavapipe makes every update under a branch a masked store.
      bool data = w > 0.0;
      accumulateTerm(t, data ? j0 : vec3(0.0), data ? j1 : vec3(0.0), data ? r : 0.0, data ? w : 0.0, false);
    }
    s = workgroupTotal(t);
  } else {
    float acc[VKL_REDUCE_VALUES];
    [[unroll]] for (int k = 0; k < VKL_REDUCE_VALUES; ++k) acc[k] = 0.0;
    for (uint g = gl_LocalInvocationID.x; g < p.count; g += gl_WorkGroupSize.x)
      [[unroll]] for (int k = 0; k < VKL_REDUCE_VALUES; ++k) acc[k] += texelFetch(data_in, int(g * VKL_REDUCE_STRIDE + k)).x;
    s = workgroupTotal(acc);
  }
  if (gl_LocalInvocationID.x < VKL_REDUCE_VALUES) data_out[gl_WorkGroupID.x * VKL_REDUCE_STRIDE + gl_LocalInvocationID.x] = s;
}
