#version 460
// Shaded RGB-D rendering, fragment stage: albedo from the texture (bilinear, fetched from a
// storage buffer so no sampler plumbing is needed), vertex colour or a diffuse constant;
// Lambert shading with ambient; outputs colour (alpha = albedo luminance, used by the depth
// noise model for dark surfaces), camera depth z and the instance id.
#extension GL_GOOGLE_include_directive : require
#include "core/render/layout.h"

layout(std430, binding = 0) readonly buffer Textures { uint texels[]; };
layout(push_constant) uniform Push { ShadedDrawParams p; };
layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec2 v_uv;
layout(location = 2) in vec3 v_color;
layout(location = 3) in vec3 v_pos;
layout(location = 0) out vec4 out_color;
layout(location = 1) out float out_depth;
layout(location = 2) out uint out_id;

vec3 texel(ivec2 t) {
  t = clamp(t, ivec2(0), ivec2(int(p.texture_width) - 1, int(p.texture_height) - 1));
  return unpackUnorm4x8(texels[p.texture_offset + uint(t.y) * p.texture_width + uint(t.x)]).rgb;
}

void main() {
  vec3 albedo = unpackUnorm4x8(p.diffuse_rgba8).rgb;
  if (p.texture_width > 0u) {
    // OBJ uv: v up; image rows go down. Texel centres at +0.5.
    vec2 st = vec2(fract(v_uv.x), 1.0 - fract(v_uv.y)) * vec2(p.texture_width, p.texture_height) - 0.5;
    ivec2 i0 = ivec2(floor(st));
    vec2 f = st - vec2(i0);
    albedo = mix(mix(texel(i0), texel(i0 + ivec2(1, 0)), f.x), mix(texel(i0 + ivec2(0, 1)), texel(i0 + ivec2(1, 1)), f.x), f.y);
  } else if (p.use_vertex_color != 0u) {
    albedo = v_color;
  }
  vec3 n = normalize(v_normal);
  if (dot(n, v_pos) > 0.0) n = -n;  // two-sided: face the camera
  vec3 l = vec3(p.light_x, p.light_y, p.light_z);
  vec3 head = normalize(-v_pos);
  float shade = 0.35 + 0.45 * max(dot(n, l), 0.0) + 0.25 * max(dot(n, head), 0.0);
  out_color = vec4(clamp(albedo * shade, 0.0, 1.0), dot(albedo, vec3(0.299, 0.587, 0.114)));
  out_depth = v_pos.z;
  out_id = p.instance_id;
}
