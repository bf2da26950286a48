#version 460
// Surfel splats in compute (rasterising two triangles per surfel is set-up bound on CPU Vulkan):
// each surfel covers the pixels within its projected radius. Variant 0 keeps the nearest depth
// per pixel (atomicMin on the float bits, which order like the floats for positive values);
// variant 1 then writes the index of the surfel holding that depth. view_resolve.frag shades.
#extension GL_GOOGLE_include_directive : require
#include "host_device.h"
#include "view_common.glsl"

layout(local_size_x = 256) in;
layout(constant_id = VKL_SPEC_VARIANT) const uint kVariant = 0;

layout(std430, binding = 1) readonly buffer Surfels { ViewSurfel surfels[]; };
layout(std430, binding = 2) buffer Depth { uint depth_bits[]; };
layout(std430, binding = 3) buffer Index { uint surfel_index[]; };
layout(push_constant) uniform Push { ViewSplatParams p; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= p.surfel_count) return;
  // Only position and radius: most of the struct is for the resolve pass.
  vec3 c = (toMat4(view.T_camera_world) * vec4(surfels[i].px, surfels[i].py, surfels[i].pz, 1.0)).xyz;
  if (c.z <= view.near_m || c.z >= view.far_m) return;
  float u = view.fx * c.x / c.z + view.cx, v = view.fy * c.y / c.z + view.cy;
  // At least the centre pixel; at most max_radius_px (very near surfels leave gaps, not stalls).
  float r = min(surfels[i].radius * view.fx / c.z, p.max_radius_px);
  if (u + r < -0.5 || v + r < -0.5 || u - r > view.width - 0.5 || v - r > view.height - 0.5) return;
  int ri = int(ceil(r));
  int w = int(view.width), h = int(view.height);
  int cu = int(round(u)), cv = int(round(v));
  uint bits = floatBitsToUint(c.z);
  for (int dv = -ri; dv <= ri; ++dv)
    for (int du = -ri; du <= ri; ++du) {
      int x = cu + du, y = cv + dv;
      if (x < 0 || y < 0 || x >= w || y >= h) continue;
      if ((du != 0 || dv != 0) && float(du * du + dv * dv) > r * r) continue;
      uint pixel = uint(y * w + x);
      if (kVariant == 0) {
        atomicMin(depth_bits[pixel], bits);
      } else if (depth_bits[pixel] == bits) {
        surfel_index[pixel] = i;
      }
    }
}
