#version 460
// Label rasteriser, finish pass. One thread per 32-pixel mask word of one frame's image row
// (workgroup y = frame of the batch), so a thread owns its mask words and writes them with plain
// stores; per-object counts and boxes are reduced over the subgroup, then one atomic per value.
// (One thread per pixel with atomicOr on shared mask words is much slower on lavapipe, where
// atomics and subgroup operations run per lane on CPU threads; docs/benchmarks.md.) From the per-object
// nearest depths it writes:
//  - labels: class id (low 16 bits) | instance id (high 16 bits) of the nearest object, where
//    that object is visible; rendered depth (nearest surface, metres, 0 = none);
//  - per object amodal and visible masks (bit per pixel, rows padded to words);
//  - per object counts and boxes.
// Visibility follows bop_toolkit's 'bop19' rule (Hodan et al., BOP 2019) when sensor depth is
// given: visible where d_object - d_sensor <= delta or the sensor has no depth. Without sensor
// depth an object is visible where it is the nearest one.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_vote : require
#include "core/render/layout.h"

layout(local_size_x = 64) in;
// Inputs read as texels (gpu::BindingKind::Texel*).
layout(binding = 0) uniform usamplerBuffer object_depth;  // [slot][pixel]
layout(binding = 1) uniform samplerBuffer sensor_depth;   // [frame][pixel]
layout(binding = 2) uniform usamplerBuffer object_ids;    // [object]
layout(std430, binding = 3) writeonly buffer Labels { uint labels[]; };            // [frame][pixel]
layout(std430, binding = 4) writeonly buffer Depth { float depth_out[]; };         // [frame][pixel]
layout(std430, binding = 5) writeonly buffer Masks { uint masks[]; };  // [slot][2][rows][words]: amodal, visible
layout(std430, binding = 6) buffer Stats { uint stats[]; };            // [slot][VKL_LABEL_STATS]
// Per slot: the object's projected bounding box in canvas pixels (x0, y0, x1, y1 inclusive),
// from its mesh bounds; the object has no depth outside it, so words outside it skip the object.
layout(binding = 7) uniform usamplerBuffer rects;
layout(push_constant) uniform Push { LabelFinishParams p; };

const uint kNone = 0xffffffffu;

// Reductions over the subgroup, then one atomic per value; every invocation of the subgroup
// calls these together (callers skip an object only when the whole subgroup does).
void addAmodal(uint slot, uint amodal, uint n_valid) {
  uint n_img = subgroupAdd(bitCount(amodal));
  n_valid = subgroupAdd(n_valid);
  if (subgroupElect()) {
    uint s = slot * VKL_LABEL_STATS;
    if (n_img > 0u) atomicAdd(stats[s + VKL_LABEL_STAT_COUNT_IMAGE], n_img);
    if (n_valid > 0u) atomicAdd(stats[s + VKL_LABEL_STAT_COUNT_VALID], n_valid);
  }
}

void addVisible(uint slot, uint visible, uint u0, uint v) {
  uint n_vis = subgroupAdd(bitCount(visible));
  uint min_x = subgroupMin(visible != 0u ? u0 + uint(findLSB(visible)) : kNone);
  uint max_x = subgroupMax(visible != 0u ? u0 + uint(findMSB(visible)) : 0u);
  uint min_y = subgroupMin(visible != 0u ? v : kNone);
  uint max_y = subgroupMax(visible != 0u ? v : 0u);
  if (subgroupElect() && n_vis > 0u) {
    uint s = slot * VKL_LABEL_STATS;
    atomicAdd(stats[s + VKL_LABEL_STAT_COUNT_VISIB], n_vis);
    atomicMin(stats[s + VKL_LABEL_STAT_VIS_BOX + 0], min_x);
    atomicMin(stats[s + VKL_LABEL_STAT_VIS_BOX + 1], min_y);
    atomicMax(stats[s + VKL_LABEL_STAT_VIS_BOX + 2], max_x);
    atomicMax(stats[s + VKL_LABEL_STAT_VIS_BOX + 3], max_y);
  }
}

void main() {
  uint words_per_row = (p.image_width + 31u) / 32u;
  uint mask_words = words_per_row * p.image_height;
  uint npix = p.image_width * p.image_height;
  uint w = gl_GlobalInvocationID.x;
  uint frame = gl_WorkGroupID.y;
  bool in_image = w < mask_words;
  uint v = in_image ? w / words_per_row : 0u;
  uint u0 = (w % words_per_row) * 32u;
  uint n_px = in_image ? min(32u, p.image_width - u0) : 0u;  // the last word of a row may be partial
  uint first = frame * npix + v * p.image_width + u0;        // this word's first pixel in [frame][pixel]
  uint cu0 = u0 + p.margin_x, cv = v + p.margin_y;           // ... on the canvas
  float empty = uintBitsToFloat(VKL_LABEL_DEPTH_EMPTY);

  // Every buffer access costs a gather on lavapipe (a store, a per-lane loop), so each value is
  // loaded once and each object only over the part of this word inside its projected box.
  float sensor[32], dmin[32];
  uint nearest[32];
  for (uint i = 0; i < n_px; ++i) {
    sensor[i] = p.has_sensor != 0u ? texelFetch(sensor_depth, int(first + i)).x : 0.0;
    dmin[i] = empty;
    nearest[i] = kNone;
  }
  // Per object: its amodal mask word; with sensor depth also its visible mask word (BOP's test
  // needs only the object's own depth); the nearest object per pixel.
  for (uint k = 0; k < p.objects; ++k) {
    uint slot = frame * p.objects + k;
    uvec4 r = texelFetch(rects, int(slot));
    uint i0 = max(r.x, cu0) - cu0, i1 = min(r.z + 1u, cu0 + n_px) - cu0;
    bool hit = cv >= r.y && cv <= r.w && r.x < cu0 + n_px && r.z >= cu0;
    if (!subgroupAny(hit)) continue;  // uniform per subgroup: the reductions stay valid
    uint amodal = 0u, visible = 0u, n_valid = 0u;
    if (hit) {
      uint base = slot * npix + (first - frame * npix);
      for (uint i = i0; i < i1; ++i) {
        float d = uintBitsToFloat(texelFetch(object_depth, int(base + i)).x);
        if (!(d < empty)) continue;
        amodal |= 1u << i;
        if (d < dmin[i]) {
          dmin[i] = d;
          nearest[i] = k;
        }
        if (sensor[i] > 0.0) ++n_valid;
        if (d - sensor[i] <= p.delta_m || sensor[i] <= 0.0) visible |= 1u << i;
      }
      uint word = slot * 2u * mask_words + w;
      masks[word] = amodal;
      if (p.has_sensor != 0u) masks[word + mask_words] = visible;
    }
    addAmodal(slot, amodal, p.has_sensor != 0u ? n_valid : 0u);
    if (p.has_sensor != 0u) addVisible(slot, visible, u0, v);
  }
  // Without sensor depth an object is visible where it is the nearest.
  if (p.has_sensor == 0u)
    for (uint k = 0; k < p.objects; ++k) {
      uint slot = frame * p.objects + k;
      uvec4 r = texelFetch(rects, int(slot));
      bool hit = cv >= r.y && cv <= r.w && r.x < cu0 + n_px && r.z >= cu0;
      if (!subgroupAny(hit)) continue;
      uint visible = 0u;
      for (uint i = 0; i < n_px; ++i)
        if (nearest[i] == k) visible |= 1u << i;
      if (hit) masks[slot * 2u * mask_words + mask_words + w] = visible;
      addVisible(slot, visible, u0, v);
    }
  // Labels and rendered depth of the nearest object.
  for (uint i = 0; i < n_px; ++i) {
    bool labelled = nearest[i] != kNone;
    if (labelled && p.has_sensor != 0u) labelled = dmin[i] - sensor[i] <= p.delta_m || sensor[i] <= 0.0;
    labels[first + i] = labelled ? texelFetch(object_ids, int(nearest[i])).x : 0u;
    depth_out[first + i] = nearest[i] != kNone ? dmin[i] : 0.0;
  }
}
