#version 460
// Model prediction, gather: the surfel chosen at each pixel gives the predicted vertex (where
// the pixel's ray meets the surfel's disc) and normal (world frame, w = 1 valid), colour and
// intensity (as intensity.comp; -1 where nothing is predicted). VARIANT 1 only turns the splat
// keys into surfel indices (fusion's index map).
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(binding = 0) uniform usamplerBuffer surfels;  // Surfel[] read as texels (fetchSurfel)
layout(binding = 1) uniform usamplerBuffer keys;  // the splat's 64-bit keys as 32-bit texels: low word first
layout(std430, binding = 2) writeonly buffer IndexMap { uint index_map[]; };  // surfel index
layout(std430, binding = 3) writeonly buffer Vertex { vec4 vertex[]; };
layout(std430, binding = 4) writeonly buffer Normal { vec4 normal[]; };
layout(std430, binding = 5) writeonly buffer Color { uint color[]; };
layout(std430, binding = 6) writeonly buffer Intensity { float intensity[]; };
layout(push_constant) uniform Push { PredictParams p; };
layout(constant_id = VKL_SPEC_VARIANT) const uint INDEX_ONLY = 0;

void main() {
  uvec2 px = gl_GlobalInvocationID.xy;
  if (px.x >= p.width || px.y >= p.height) return;
  uint pix = px.y * p.width + px.x;
  uint key = texelFetch(keys, int(2u * pix)).x;  // centre distance and index; all ones: empty
  uint id = key == VKL_EMPTY_KEY ? key : key & ((1u << VKL_SPLAT_INDEX_BITS) - 1u);
  index_map[pix] = id;
  if (INDEX_ONLY != 0u) return;
  if (id == VKL_EMPTY_KEY) {
    vertex[pix] = vec4(0.0);
    normal[pix] = vec4(0.0);
    color[pix] = 0u;
    intensity[pix] = -1.0;
    return;
  }
  Surfel s = fetchSurfel(surfels, id);
  vec3 nw = decodeNormal(s.normal);
  vec3 c = transformPoint(p.T_camera_world, vec3(s.x, s.y, s.z));
  vec3 n = rotateVector(p.T_camera_world, nw);
  vec3 ray = vec3((float(px.x) - p.cx) / p.fx, (float(px.y) - p.cy) / p.fy, 1.0);
  vec3 hit = (dot(n, c) / dot(n, ray)) * ray;
  vertex[pix] = vec4(inverseTransformPoint(p.T_camera_world, hit), 1.0);
  normal[pix] = vec4(nw, 1.0);
  color[pix] = s.color;
  intensity[pix] = luma(s.color);
}
