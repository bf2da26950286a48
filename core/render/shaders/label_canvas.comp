#version 460
// Label rasteriser, canvas statistics (one thread per canvas mask word in the object's box, per
// object and frame of the batch): amodal pixel count on the enlarged canvas (BOP px_count_all)
// and the amodal box in canvas pixels.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_vote : require
#include "core/render/layout.h"

layout(local_size_x = 256) in;
layout(binding = 0) uniform usamplerBuffer canvas_bits;  // [slot][rows][words]
layout(std430, binding = 1) buffer Stats { uint stats[]; };                       // [slot][VKL_LABEL_STATS]
layout(binding = 2) uniform usamplerBuffer rects;  // see label_finish.comp
layout(push_constant) uniform Push { LabelFinishParams p; };

void main() {
  uint words_per_row = (p.canvas_width + 31u) / 32u;
  uint words = words_per_row * p.canvas_height;
  uint k = gl_GlobalInvocationID.y;                      // object; uniform within a workgroup
  uint slot = gl_GlobalInvocationID.z * p.objects + k;  // z: frame of the batch
  // Threads cover the words of the object's projected box only (the dispatch is sized for the
  // largest box of the batch): the rest of the canvas holds no bit of it.
  uvec4 r = texelFetch(rects, int(slot));
  uint box_words = r.z / 32u - r.x / 32u + 1u;
  uint t = gl_GlobalInvocationID.x;
  uint row = r.y + t / box_words, x0 = (r.x / 32u + t % box_words) * 32u;
  bool in_rect = row <= r.w;
  if (!subgroupAny(in_rect)) return;  // whole subgroup leaves together
  uint bits = in_rect ? texelFetch(canvas_bits, int(slot * words + row * words_per_row + x0 / 32u)).x : 0u;
  uint n = subgroupAdd(bitCount(bits));
  uint min_x = subgroupMin(bits != 0u ? x0 + uint(findLSB(bits)) : 0xffffffffu);
  uint max_x = subgroupMax(bits != 0u ? x0 + uint(findMSB(bits)) : 0u);
  uint min_y = subgroupMin(bits != 0u ? row : 0xffffffffu);
  uint max_y = subgroupMax(bits != 0u ? row : 0u);
  if (subgroupElect() && n > 0u) {
    uint s = slot * VKL_LABEL_STATS;
    atomicAdd(stats[s + VKL_LABEL_STAT_COUNT_ALL], n);
    atomicMin(stats[s + VKL_LABEL_STAT_OBJ_BOX + 0], min_x);
    atomicMin(stats[s + VKL_LABEL_STAT_OBJ_BOX + 1], min_y);
    atomicMax(stats[s + VKL_LABEL_STAT_OBJ_BOX + 2], max_x);
    atomicMax(stats[s + VKL_LABEL_STAT_OBJ_BOX + 3], max_y);
  }
}
