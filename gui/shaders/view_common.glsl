// Shared by the view renderer's shaders: the view camera's transform and projection.
#include "gui/layout.h"

mat4 toMat4(float m[16]) {
  return mat4(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11], m[12], m[13], m[14],
              m[15]);
}

// Camera-frame point to clip space: u = fx x/z + cx in pixels, ndc = 2 (u + 0.5) / W - 1,
// multiplied through by w = z; depth maps [near, far] to [0, 1].
vec4 projectCamera(ViewParams view, vec3 c) {
  float z = c.z;
  float x_clip = 2.0 * (view.fx * c.x + (view.cx + 0.5) * z) / view.width - z;
  float y_clip = 2.0 * (view.fy * c.y + (view.cy + 0.5) * z) / view.height - z;
  float z_clip = view.far_m * (z - view.near_m) / (view.far_m - view.near_m);
  return vec4(x_clip, y_clip, z_clip, z);
}

vec4 projectWorld(ViewParams view, vec3 w) {
  return projectCamera(view, (toMat4(view.T_camera_world) * vec4(w, 1.0)).xyz);
}
