#version 460
// Vertex and normal maps from metric depth (KinectFusion Sec. 3.2): v(u) = D(u) K^-1 [u, 1],
// n(u) = normalize((v(u+1,v) - v(u,v)) x (v(u,v+1) - v(u,v))), flipped to face the camera.
// w = 1 marks valid entries; missing depth, the last row/column, or a missing neighbour gives
// (0,0,0,0). Pixel centres are at integer coordinates.
#extension GL_GOOGLE_include_directive : require
#include "core/kernels/layout.h"

layout(local_size_x_id = VKL_SPEC_WORKGROUP_X, local_size_y_id = VKL_SPEC_WORKGROUP_Y) in;
layout(binding = 0) uniform samplerBuffer depth;
layout(std430, binding = 1) writeonly buffer OutVertex { vec4 vertex[]; };
layout(std430, binding = 2) writeonly buffer OutNormal { vec4 normal[]; };
layout(push_constant) uniform Push { VertexNormalParams p; };

vec3 backProject(int u, int v, float d) {
  return vec3((float(u) - p.cx) / p.fx * d, (float(v) - p.cy) / p.fy * d, d);
}

void main() {
  ivec2 px = ivec2(gl_GlobalInvocationID.xy);
  if (px.x >= int(p.width) || px.y >= int(p.height)) return;
  int i = px.y * int(p.width) + px.x;
  float d = texelFetch(depth, int(i)).x;
  vec4 vout = vec4(0.0), nout = vec4(0.0);
  if (d > 0.0) {
    vec3 v00 = backProject(px.x, px.y, d);
    vout = vec4(v00, 1.0);
    if (px.x + 1 < int(p.width) && px.y + 1 < int(p.height)) {
      float d10 = texelFetch(depth, int(i + 1)).x;
      float d01 = texelFetch(depth, int(i + int(p.width))).x;
      if (d10 > 0.0 && d01 > 0.0) {
        vec3 n = cross(backProject(px.x + 1, px.y, d10) - v00, backProject(px.x, px.y + 1, d01) - v00);
        float len = length(n);
        if (len > 0.0) {
          n /= len;
          if (dot(n, v00) > 0.0) n = -n;
          nout = vec4(n, 1.0);
        }
      }
    }
  }
  vertex[i] = vout;
  normal[i] = nout;
}
