#version 460
// Label rasteriser, fragment stage: no colour attachments; every fragment of every object
// (occluded or not, hence no early depth test) records
//  - the object's amodal coverage on the canvas (one bit per canvas pixel), and
//  - inside the image, the object's nearest camera depth (atomicMin on the float's bits, which
//    orders like the value for positive floats).
// The finish pass turns these into labels, visible masks and per-object statistics.
#extension GL_GOOGLE_include_directive : require
#include "core/render/layout.h"

layout(std430, binding = 0) buffer ObjectDepth { uint object_depth[]; };  // [objects][image pixels]
layout(std430, binding = 1) buffer CanvasBits { uint canvas_bits[]; };    // [objects][canvas rows][words per row]
layout(push_constant) uniform Push { LabelDrawParams p; };

void main() {
  uint cu = uint(gl_FragCoord.x), cv = uint(gl_FragCoord.y);
  // Rows are padded to whole 32-bit words so a word never spans two rows.
  uint words_per_row = (p.canvas_width + 31u) / 32u;
  uint word = p.object_slot * words_per_row * p.canvas_height + cv * words_per_row + cu / 32u;
  atomicOr(canvas_bits[word], 1u << (cu % 32u));
  int u = int(cu) - int(p.margin_x), v = int(cv) - int(p.margin_y);
  if (u >= 0 && v >= 0 && u < int(p.image_width) && v < int(p.image_height)) {
    float z = 1.0 / gl_FragCoord.w;  // clip w = camera z
    uint idx = p.object_slot * p.image_width * p.image_height + uint(v) * p.image_width + uint(u);
    atomicMin(object_depth[idx], floatBitsToUint(z));
  }
}
