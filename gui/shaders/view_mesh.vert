#version 460
// A mesh in place: object -> world -> view camera; headlight shading in the fragment stage.
#extension GL_GOOGLE_include_directive : require
#include "view_common.glsl"

layout(std430, binding = 0) readonly buffer View { ViewParams view; };

layout(location = 0) in vec3 position;  // object frame, metres
layout(location = 1) in vec3 normal;
layout(push_constant) uniform Push { ViewDrawParams p; };

layout(location = 0) out vec3 world;
layout(location = 1) out vec3 normal_camera;
layout(location = 2) out vec3 point_camera;

void main() {
  mat4 T_world_object = toMat4(p.T_world_object);
  mat4 T_camera_object = toMat4(view.T_camera_world) * T_world_object;
  world = (T_world_object * vec4(position, 1.0)).xyz;
  point_camera = (T_camera_object * vec4(position, 1.0)).xyz;
  normal_camera = mat3(T_camera_object) * normal;
  gl_Position = projectCamera(view, point_camera);
  // Depth as if 5 mm nearer: a mesh in place wins over the surfels of the surface it explains
  // (they lie within sensor noise of it), so an alignment is seen, not speckled by the map.
  vec4 pulled = projectCamera(view, point_camera * max(0.0, 1.0 - 0.005 / length(point_camera)));
  gl_Position.z = pulled.z / pulled.w * gl_Position.w;
}
