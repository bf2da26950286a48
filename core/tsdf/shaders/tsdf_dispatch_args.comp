#version 460
// Sizes the frame's integrate dispatch (a workgroup per BLOCKS listed blocks) on the device, so
// a frame is one submission without a readback in between.
#extension GL_GOOGLE_include_directive : require
#include "core/tsdf/layout.h"

layout(local_size_x = 1) in;
layout(constant_id = VKL_SPEC_TSDF_BLOCKS) const uint BLOCKS = 1u;  // as tsdf_integrate.comp's
layout(std430, binding = 0) readonly buffer Volume { VolumeParams vol; };
layout(std430, binding = 1) buffer Counters { uint counters[]; };

void main() {
  uint groups = (min(counters[VKL_TSDF_VISIBLE], vol.capacity) + BLOCKS - 1u) / BLOCKS;
  counters[VKL_TSDF_INTEGRATE_ARGS] = min(groups, VKL_TSDF_GROUPS_X);
  counters[VKL_TSDF_INTEGRATE_ARGS + 1u] = (groups + VKL_TSDF_GROUPS_X - 1u) / VKL_TSDF_GROUPS_X;
  counters[VKL_TSDF_INTEGRATE_ARGS + 2u] = 1u;
}
