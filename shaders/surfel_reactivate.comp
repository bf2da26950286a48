#version 460
// Loop closure / relocalisation: the surfels of a prediction's index map become active again
// (last_seen = now), so fusion updates the old surface instead of growing a second copy.
// Several pixels may name one surfel; they all write the same value.
#extension GL_GOOGLE_include_directive : require
#include "host_device.h"

layout(local_size_x = 256) in;
layout(std430, binding = 0) buffer Surfels { Surfel surfels[]; };
layout(std430, binding = 1) readonly buffer IndexMap { uint index_map[]; };
layout(push_constant) uniform Push { DeformParams p; };

void main() {
  uint pix = gl_GlobalInvocationID.x;
  if (pix >= p.count) return;
  uint id = index_map[pix];
  if (id != VKL_EMPTY_KEY) surfels[id].last_seen = p.time;
}
