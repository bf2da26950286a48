#version 460
// Label rasteriser, finish pass (one thread per image pixel). From the per-object nearest
// depths it writes, for one frame:
//  - labels: class id (low 16 bits) | instance id (high 16 bits) of the nearest object, where
//    that object is visible; rendered depth (nearest surface, metres, 0 = none);
//  - per object amodal and visible masks (bit per pixel, rows padded to words);
//  - per object counts and boxes (atomics after subgroup reduction).
// Visibility follows bop_toolkit's 'bop19' rule (Hodan et al., BOP 2019) when sensor depth is
// given: visible where d_object - d_sensor <= delta or the sensor has no depth. Without sensor
// depth an object is visible where it is the nearest one.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_vote : require
#include "host_device.h"

layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, binding = 0) readonly buffer ObjectDepth { uint object_depth[]; };  // [slot][pixel]
layout(std430, binding = 1) readonly buffer SensorDepth { float sensor_depth[]; };  // [frame][pixel]
layout(std430, binding = 2) readonly buffer ObjectIds { uint object_ids[]; };       // [object]
layout(std430, binding = 3) writeonly buffer Labels { uint labels[]; };            // [frame][pixel]
layout(std430, binding = 4) writeonly buffer Depth { float depth_out[]; };         // [frame][pixel]
layout(std430, binding = 5) buffer Masks { uint masks[]; };      // [slot][2][rows][words]: amodal, visible
layout(std430, binding = 6) buffer Stats { uint stats[]; };      // [slot][VKL_LABEL_STATS]
// Per slot: the object's projected bounding box in canvas pixels (x0, y0, x1, y1 inclusive),
// from its mesh bounds; subgroups entirely outside it skip the object.
layout(std430, binding = 7) readonly buffer Rects { uvec4 rects[]; };
layout(push_constant) uniform Push { LabelFinishParams p; };

void main() {
  uint u = gl_GlobalInvocationID.x, v = gl_GlobalInvocationID.y;
  bool inside = u < p.image_width && v < p.image_height;
  uint npix = p.image_width * p.image_height;
  uint pix = v * p.image_width + u;
  uint words_per_row = (p.image_width + 31u) / 32u;
  uint mask_words = words_per_row * p.image_height;

  float sensor = 0.0;
  if (inside && p.has_sensor != 0u) sensor = sensor_depth[p.frame * npix + pix];
  uint nearest = 0xffffffffu;
  float dmin = uintBitsToFloat(VKL_LABEL_DEPTH_EMPTY);
  uvec2 canvas_px = uvec2(u + p.margin_x, v + p.margin_y);
  if (inside)
    for (uint k = 0; k < p.objects; ++k) {
      uvec4 r = rects[p.frame * p.objects + k];
      if (any(lessThan(canvas_px, r.xy)) || any(greaterThan(canvas_px, r.zw))) continue;
      float d = uintBitsToFloat(object_depth[(p.frame * p.objects + k) * npix + pix]);
      if (d < dmin) {
        dmin = d;
        nearest = k;
      }
    }

  for (uint k = 0; k < p.objects; ++k) {
    uint slot = p.frame * p.objects + k;
    uvec4 rect = rects[slot];
    bool in_rect = inside && all(greaterThanEqual(canvas_px, rect.xy)) && all(lessThanEqual(canvas_px, rect.zw));
    if (!subgroupAny(in_rect)) continue;  // uniform per subgroup: the reductions below stay valid
    float d = in_rect ? uintBitsToFloat(object_depth[slot * npix + pix]) : uintBitsToFloat(VKL_LABEL_DEPTH_EMPTY);
    bool amodal = d < uintBitsToFloat(VKL_LABEL_DEPTH_EMPTY);
    bool valid = amodal && sensor > 0.0;
    bool visible = amodal && (p.has_sensor != 0u ? (d - sensor <= p.delta_m || sensor <= 0.0) : k == nearest);
    uint word = slot * 2u * mask_words + v * words_per_row + u / 32u;
    if (amodal) atomicOr(masks[word], 1u << (u % 32u));
    if (visible) atomicOr(masks[word + mask_words], 1u << (u % 32u));
    uint n_img = subgroupAdd(amodal ? 1u : 0u);
    uint n_valid = subgroupAdd(valid ? 1u : 0u);
    uint n_vis = subgroupAdd(visible ? 1u : 0u);
    uint min_x = subgroupMin(visible ? u : 0xffffffffu), min_y = subgroupMin(visible ? v : 0xffffffffu);
    uint max_x = subgroupMax(visible ? u : 0u), max_y = subgroupMax(visible ? v : 0u);
    if (subgroupElect()) {
      uint s = slot * VKL_LABEL_STATS;
      if (n_img > 0u) atomicAdd(stats[s + VKL_LABEL_STAT_COUNT_IMAGE], n_img);
      if (n_valid > 0u) atomicAdd(stats[s + VKL_LABEL_STAT_COUNT_VALID], n_valid);
      if (n_vis > 0u) {
        atomicAdd(stats[s + VKL_LABEL_STAT_COUNT_VISIB], n_vis);
        atomicMin(stats[s + VKL_LABEL_STAT_VIS_BOX + 0], min_x);
        atomicMin(stats[s + VKL_LABEL_STAT_VIS_BOX + 1], min_y);
        atomicMax(stats[s + VKL_LABEL_STAT_VIS_BOX + 2], max_x);
        atomicMax(stats[s + VKL_LABEL_STAT_VIS_BOX + 3], max_y);
      }
    }
  }

  if (inside) {
    bool labelled = nearest != 0xffffffffu;
    if (labelled && p.has_sensor != 0u) labelled = dmin - sensor <= p.delta_m || sensor <= 0.0;
    labels[p.frame * npix + pix] = labelled ? object_ids[nearest] : 0u;
    depth_out[p.frame * npix + pix] = nearest != 0xffffffffu ? dmin : 0.0;
  }
}
