#version 460
// Sizes the frame's integrate dispatch (one workgroup per listed block) on the device, so a
// frame is one submission without a readback in between.
#extension GL_GOOGLE_include_directive : require
#include "core/tsdf/layout.h"

layout(local_size_x = 1) in;
layout(std430, binding = 0) readonly buffer Volume { VolumeParams vol; };
layout(std430, binding = 1) buffer Counters { uint counters[]; };

void main() {
  uint listed = min(counters[VKL_TSDF_VISIBLE], vol.capacity);
  counters[VKL_TSDF_INTEGRATE_ARGS] = min(listed, VKL_TSDF_GROUPS_X);
  counters[VKL_TSDF_INTEGRATE_ARGS + 1u] = (listed + VKL_TSDF_GROUPS_X - 1u) / VKL_TSDF_GROUPS_X;
  counters[VKL_TSDF_INTEGRATE_ARGS + 2u] = 1u;
}
