#version 460
// Shades the splatted surfels (view_splat.comp): colour, normal or confidence of the pixel's
// surfel, and for picking the point where the pixel's ray meets the surfel's disc; depth for the
// meshes drawn after it.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "view_common.glsl"

// Both read as texels: ViewSurfel[] as 3 uvec4 per surfel; the splat keys (uint64: depth bits,
// index) as 32-bit words, the index being the low (first, little-endian) word.
layout(binding = 0) uniform usamplerBuffer surfels;
layout(binding = 1) uniform usamplerBuffer nearest;
layout(push_constant) uniform Push { ViewMapParams p; };
layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_pick;

// VKL_VIEW_CONFIDENCE (gui/layout.h); gui::confidenceColor is the same on the CPU.
vec3 confidenceColor(float c, float stable) {
  if (c < stable) return mix(vec3(VKL_CONF_LOW), vec3(VKL_CONF_UNSTABLE), max(c, 0.0) / stable);
  return mix(vec3(VKL_CONF_STABLE), vec3(VKL_CONF_HIGH), min((c - stable) / ((VKL_CONF_TOP - 1.0) * stable), 1.0));
}

void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  uint i = texelFetch(nearest, 2 * (px.y * int(p.view.width) + px.x)).x;
  if (i == 0xffffffffu) discard;
  vec4 pr = uintBitsToFloat(texelFetch(surfels, int(3u * i))), nc = uintBitsToFloat(texelFetch(surfels, int(3u * i + 1u)));
  uint rgba = texelFetch(surfels, int(3u * i + 2u)).x;
  vec3 n = nc.xyz, centre = pr.xyz;
  float radius = pr.w, confidence = nc.w;
  mat4 T = toMat4(p.view.T_camera_world);
  vec3 n_c = mat3(T) * n, p_c = (T * vec4(centre, 1.0)).xyz;
  vec3 ray = vec3((float(px.x) - p.view.cx) / p.view.fx, (float(px.y) - p.view.cy) / p.view.fy, 1.0);
  // The ray through the pixel centre meets the disc's plane; fall back to the centre when it
  // grazes the plane or lands outside the disc.
  float denom = dot(n_c, ray);
  vec3 hit = p_c;
  if (abs(denom) > 1e-3) {
    vec3 x = ray * (dot(n_c, p_c) / denom);
    if (distance(x, p_c) <= radius && x.z > p.view.near_m) hit = x;
  }
  vec3 rgb = unpackUnorm4x8(rgba).rgb;
  if (p.view.mode == VKL_VIEW_NORMALS) rgb = 0.5 * n + 0.5;
  if (p.view.mode == VKL_VIEW_CONFIDENCE) rgb = confidenceColor(confidence, p.view.stable_confidence);
  out_color = vec4(rgb, 1.0);
  // Back to world without inverting T: offset from the centre, rotated by the transpose.
  out_pick = vec4(centre + transpose(mat3(T)) * (hit - p_c), float(VKL_PICK_MAP));
  gl_FragDepth = p.view.far_m * (hit.z - p.view.near_m) / ((p.view.far_m - p.view.near_m) * hit.z);
}
