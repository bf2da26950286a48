#version 460
// Model-to-model registration (local/global loop closure): a model prediction (world-frame
// vertex/normal maps) re-expressed in the frame of the camera it was predicted from, so the
// frame-to-model tracker can register it against another prediction. w = 0 stays invalid.
#extension GL_GOOGLE_include_directive : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, binding = 0) readonly buffer VertexWorld { vec4 vertex_world[]; };
layout(std430, binding = 1) readonly buffer NormalWorld { vec4 normal_world[]; };
layout(std430, binding = 2) readonly buffer ColorIn { uint color_in[]; };
layout(std430, binding = 3) writeonly buffer VertexCam { vec4 vertex_cam[]; };
layout(std430, binding = 4) writeonly buffer NormalCam { vec4 normal_cam[]; };
layout(std430, binding = 5) writeonly buffer ColorOut { uint color_out[]; };
layout(push_constant) uniform Push { ViewTransformParams p; };

void main() {
  uvec2 px = gl_GlobalInvocationID.xy;
  if (px.x >= p.width || px.y >= p.height) return;
  uint i = px.y * p.width + px.x;
  vec4 v = vertex_world[i], n = normal_world[i];
  bool valid = v.w > 0.0 && n.w > 0.0;
  vertex_cam[i] = valid ? vec4(transformPoint(p.T_camera_world, v.xyz), 1.0) : vec4(0.0);
  normal_cam[i] = valid ? vec4(rotateVector(p.T_camera_world, n.xyz), 1.0) : vec4(0.0);
  if (p.copy_color != 0u) color_out[i] = color_in[i];
}
