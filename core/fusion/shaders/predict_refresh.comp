#version 460
// Model prediction after fusion without a second splat (ModelPredictor::refresh). Fusion's index
// splat, taken at the same pose just before, already says which surfel each pixel sees. After
// fusion a pixel predicts the surfel it created this frame (fuse_append records it in
// pixel_surfels), else the splat's winner; either at its index after cleanup (remap), and none
// where cleanup removed it or its fused confidence is below min_conf. (Falling back to the
// surfel the pixel fused into, where a young winner is below min_conf, covered more pixels but
// tracked the LoopRoom sequence unlike a second splat; docs/benchmarks.md.) Out: keys whose low word is the surfel index (centre distance 0; all ones: none), for
// predict_gather.comp.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
layout(binding = 0) uniform usamplerBuffer surfels;        // the map after cleanup (fetchSurfel)
layout(binding = 1) uniform usamplerBuffer keys;           // fusion's splat keys as 32-bit texels, low word first
layout(binding = 2) uniform usamplerBuffer pixel_surfels;  // per pixel: its surfel before cleanup, or none
layout(binding = 3) uniform usamplerBuffer remap;          // per surfel before cleanup: its index after, or none
layout(std430, binding = 4) writeonly buffer Out { uvec2 keys_out[]; };
layout(push_constant) uniform Push { PredictRefreshParams p; };

// The surfel after cleanup, if it is kept and confident enough; VKL_EMPTY_KEY otherwise.
uint predicted(uint before) {
  if (before == VKL_EMPTY_KEY) return VKL_EMPTY_KEY;
  uint after = texelFetch(remap, int(before)).x;
  if (after == VKL_EMPTY_KEY || unpackHalf2x16(fetchSurfel(surfels, after).conf_radius).x < p.min_conf)
    return VKL_EMPTY_KEY;
  return after;
}

void main() {
  uint pix = gl_GlobalInvocationID.x;
  if (pix >= p.pixels) return;
  uint own = texelFetch(pixel_surfels, int(pix)).x;
  uint id = predicted(own != VKL_EMPTY_KEY && own >= p.first_new ? own : VKL_EMPTY_KEY);
  if (id == VKL_EMPTY_KEY) {
    uint key = texelFetch(keys, int(2u * pix)).x;
    id = predicted(key == VKL_EMPTY_KEY ? key : key & ((1u << VKL_SPLAT_INDEX_BITS) - 1u));
  }
  keys_out[pix] = uvec2(id, id == VKL_EMPTY_KEY ? VKL_EMPTY_KEY : 0u);
}
