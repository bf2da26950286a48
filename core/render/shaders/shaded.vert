#version 460
// Shaded RGB-D rendering (synthetic logs): pinhole projection with pixel centres at integer
// coordinates, as label.vert; depth attachment from z for the z-test.
#extension GL_GOOGLE_include_directive : require
#include "core/render/layout.h"

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
layout(location = 3) in vec3 color;
layout(push_constant) uniform Push { ShadedDrawParams p; };
layout(location = 0) out vec3 v_normal;  // camera frame
layout(location = 1) out vec2 v_uv;
layout(location = 2) out vec3 v_color;
layout(location = 3) out vec3 v_pos;     // camera frame

void main() {
  mat4 T = mat4(p.T_camera_object[0], p.T_camera_object[1], p.T_camera_object[2], p.T_camera_object[3],
                p.T_camera_object[4], p.T_camera_object[5], p.T_camera_object[6], p.T_camera_object[7],
                p.T_camera_object[8], p.T_camera_object[9], p.T_camera_object[10], p.T_camera_object[11],
                p.T_camera_object[12], p.T_camera_object[13], p.T_camera_object[14], p.T_camera_object[15]);
  vec3 c = (T * vec4(position, 1.0)).xyz;
  v_normal = mat3(T) * normal;
  v_uv = uv;
  v_color = color;
  v_pos = c;
  float z = c.z;
  float x_clip = 2.0 * (p.fx * c.x + (p.cx + 0.5) * z) / float(p.width) - z;
  float y_clip = 2.0 * (p.fy * c.y + (p.cy + 0.5) * z) / float(p.height) - z;
  // Depth buffer: z_ndc = 1 - near/z is monotonic in z; exact depth goes to the R32F target.
  gl_Position = vec4(x_clip, y_clip, z - p.near_m, z);
}
