#version 460
// Label rasteriser, vertex stage: object -> camera -> canvas pixels -> clip space. The canvas
// is the image enlarged by a margin on each side (BOP counts truncated silhouettes on such a
// canvas). Pixel centres at integer coordinates: pixel u covers NDC [2u/W - 1, 2(u+1)/W - 1].
#extension GL_GOOGLE_include_directive : require
#include "core/render/layout.h"

layout(location = 0) in vec3 position;  // object frame, metres
layout(push_constant) uniform Push { LabelDrawParams p; };

void main() {
  mat4 T = mat4(p.T_camera_object[0], p.T_camera_object[1], p.T_camera_object[2], p.T_camera_object[3],
                p.T_camera_object[4], p.T_camera_object[5], p.T_camera_object[6], p.T_camera_object[7],
                p.T_camera_object[8], p.T_camera_object[9], p.T_camera_object[10], p.T_camera_object[11],
                p.T_camera_object[12], p.T_camera_object[13], p.T_camera_object[14], p.T_camera_object[15]);
  vec3 c = (T * vec4(position, 1.0)).xyz;
  float z = c.z;
  // u = fx x/z + cx in canvas pixels; ndc = 2 (u + 0.5) / W - 1. Multiply through by w = z.
  float x_clip = 2.0 * (p.fx * c.x + (p.cx + 0.5) * z) / float(p.canvas_width) - z;
  float y_clip = 2.0 * (p.fy * c.y + (p.cy + 0.5) * z) / float(p.canvas_height) - z;
  // Clip-space z only clips at the near plane (0 <= z_clip <= w holds for every z >= near_m);
  // there is no depth attachment.
  gl_Position = vec4(x_clip, y_clip, (z - p.near_m) * 0.5, z);
}
