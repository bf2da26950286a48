#version 460
// Loop closure: the surfels a deformation's constraints are made of, read on the GPU under a
// grid of pixels of the two views' index maps (cell centres step / 2 + step * (column, row)),
// so that only they come back to the CPU, not the map. points[2 c] is the active view's surfel
// at cell c, points[2 c + 1] the inactive view's; time VKL_EMPTY_KEY where a view has none.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"

layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Surfels { Surfel surfels[]; };
layout(std430, binding = 1) readonly buffer ActiveIds { uint active_ids[]; };
layout(std430, binding = 2) readonly buffer InactiveIds { uint inactive_ids[]; };
layout(std430, binding = 3) writeonly buffer Points { NodePoint points[]; };
layout(push_constant) uniform Push { ConstraintGatherParams p; };

NodePoint pointOf(uint id) {
  if (id == VKL_EMPTY_KEY || id >= p.surfels) return NodePoint(0.0, 0.0, 0.0, VKL_EMPTY_KEY);
  return NodePoint(surfels[id].x, surfels[id].y, surfels[id].z, surfels[id].init_time);
}

void main() {
  uint c = gl_GlobalInvocationID.x;
  if (c >= p.cells) return;
  uint u = p.step / 2u + (c % p.columns) * p.step, v = p.step / 2u + (c / p.columns) * p.step;
  uint pix = v * p.width + u;
  points[2u * c] = pointOf(active_ids[pix]);
  points[2u * c + 1u] = pointOf(inactive_ids[pix]);
}
