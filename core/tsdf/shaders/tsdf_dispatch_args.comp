#version 460
// Sizes the frame's dispatches over its listed blocks on the device (tsdf_assign: a workgroup per
// VKL_TSDF_ASSIGN_THREADS, tsdf_integrate: per BLOCKS), so that a frame is one submission without
// a readback in between and no workgroup runs past the list.
#extension GL_GOOGLE_include_directive : require
#include "core/tsdf/layout.h"

layout(local_size_x = 1) in;
layout(constant_id = VKL_SPEC_TSDF_BLOCKS) const uint BLOCKS = 1u;  // as tsdf_integrate.comp's
layout(std430, binding = 0) readonly buffer Volume { VolumeParams vol; };
layout(std430, binding = 1) buffer Counters { uint counters[]; };

// Workgroups of `per_group` listed blocks each, VKL_TSDF_GROUPS_X a row, at counters[at].
void writeArgs(uint listed, uint per_group, uint at) {
  uint groups = (listed + per_group - 1u) / per_group;
  counters[at] = min(groups, VKL_TSDF_GROUPS_X);
  counters[at + 1u] = (groups + VKL_TSDF_GROUPS_X - 1u) / VKL_TSDF_GROUPS_X;
  counters[at + 2u] = 1u;
}

void main() {
  uint listed = min(counters[VKL_TSDF_VISIBLE], vol.capacity);
  writeArgs(listed, VKL_TSDF_ASSIGN_THREADS, VKL_TSDF_ASSIGN_ARGS);
  writeArgs(listed, BLOCKS, VKL_TSDF_INTEGRATE_ARGS);
}
