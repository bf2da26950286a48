#version 460
// Joint ICP + photometric Gauss-Newton terms at one pyramid level, reduced in place to one
// partial system per workgroup (track_solve.comp sums them). The increment x = (t, w) is applied
// as T <- exp(x) T to the estimate T = T_world_camera held in TrackState.
//  ICP (KinectFusion Sec. 3.5, ElasticFusion Eq. 1-4), per current pixel with vertex v:
//    v_w = T v projected into the prediction -> v_m, n_m (world);
//    r = n_m . (v_w - v_m),  J = [n_m, v_w x n_m]; weight: inverse axial Kinect noise variance
//    (Nguyen et al. 2012) with a Huber kernel on r / sigma(z). With `checkerboard`, only the
//    pixels with u + v even, at twice the weight, each inlier counted twice
//    (FusionConfig::icp_checkerboard_min_pixels); the photometric rows likewise.
//  Photometric (ElasticFusion Eq. 5-7, frame-to-model), per predicted pixel with v_m, I_m that
//  has texture (the prediction's list, track_select.comp):
//    p = T^-1 v_m projected into the current intensity image at (u, v);
//    r = I(u, v) - I_m,  J = [-g, g x v_m] with g = R (dI/dp), the image gradient pulled back to
//    the camera point and rotated to world; Huber kernel on r / intensity_sigma. Points hidden
//    behind the current depth are skipped.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_EXT_control_flow_attributes : require
#include "core/fusion/layout.h"
#include "fusion_common.glsl"

layout(local_size_x = 256) in;
// The maps are read as texel buffers (BindingKind::Texel*): the gathers are most of the work.
layout(binding = 0) uniform samplerBuffer cur_vertex;    // camera frame
layout(binding = 1) uniform samplerBuffer cur_normal;
layout(binding = 2) uniform samplerBuffer cur_gradient;  // (I, dI/du, dI/dv, 0)
layout(binding = 3) uniform samplerBuffer model_vertex;  // world frame
layout(binding = 4) uniform samplerBuffer model_normal;
layout(binding = 5) uniform samplerBuffer model_intensity;
layout(std430, binding = 6) readonly buffer State { TrackState state; };
layout(std430, binding = 7) writeonly buffer Partials { float partials[]; };
layout(binding = 8) uniform usamplerBuffer rgb_pixels;  // the photometric term's pixels (track_select.comp)
layout(std430, binding = 9) readonly buffer RgbCount { uint rgb_count[]; };  // [rgb_count_slot]: how many
layout(push_constant) uniform Push { TrackParams p; };
layout(constant_id = VKL_SPEC_VARIANT) const uint PHOTOMETRIC = 1;  // 0: ICP rows only
layout(constant_id = 3) const float SIGMA_A = 0.0012;
layout(constant_id = 4) const float SIGMA_B = 0.006;
layout(constant_id = 5) const float HUBER_K = 2.0;

shared float partial[64][VKL_REDUCE_VALUES];
#include "reduce_common.glsl"

float huber(float e) { return e <= HUBER_K ? 1.0 : HUBER_K / e; }

// One Gauss-Newton row; w = 0: no term at this pixel.
struct Row {
  vec3 j0, j1;
  float r, w;
};
const Row kNoRow = Row(vec3(0.0), vec3(0.0), 0.0, 0.0);

Row icpRow(uint pix, float T[12]) {
  vec4 v = texelFetch(cur_vertex, int(pix)), n = texelFetch(cur_normal, int(pix));
  if (!(v.w > 0.0 && n.w > 0.0)) return kNoRow;
  vec3 vw = transformPoint(T, v.xyz);
  vec3 nw = rotateVector(T, n.xyz);
  vec3 pm = transformPoint(p.T_model_world, vw);
  if (!(pm.z > 0.0)) return kNoRow;
  int u = int(round(p.fx * pm.x / pm.z + p.cx)), vv = int(round(p.fy * pm.y / pm.z + p.cy));
  if (u < 0 || vv < 0 || u >= int(p.width) || vv >= int(p.height)) return kNoRow;
  uint m = uint(vv) * p.width + uint(u);
  vec4 vm = texelFetch(model_vertex, int(m)), nm = texelFetch(model_normal, int(m));
  if (!(vm.w > 0.0 && nm.w > 0.0 && distance(vw, vm.xyz) < p.dist_threshold && dot(nw, nm.xyz) > p.cos_angle)) return kNoRow;
  float r = dot(nm.xyz, vw - vm.xyz);
  float sigma = SIGMA_A + SIGMA_B * (v.z - 0.4) * (v.z - 0.4);
  float w = (SIGMA_A / sigma) * (SIGMA_A / sigma) * huber(abs(r) / sigma);
  return Row(nm.xyz, cross(vw, nm.xyz), r, w);
}

Row rgbRow(uint pix, float T[12]) {
  vec4 vm = texelFetch(model_vertex, int(pix));
  float Im = texelFetch(model_intensity, int(pix)).x;
  if (!(vm.w > 0.0) || Im < 0.0) return kNoRow;
  vec3 c = inverseTransformPoint(T, vm.xyz);
  if (!(c.z > 0.0)) return kNoRow;
  float u = p.fx * c.x / c.z + p.cx, v = p.fy * c.y / c.z + p.cy;
  // Bilinear samples of central differences need a 1-pixel border (and one more on the right).
  if (!(u >= 1.0 && v >= 1.0 && u < float(p.width) - 2.0 && v < float(p.height) - 2.0)) return kNoRow;
  ivec2 q = ivec2(floor(u), floor(v));
  vec4 cv = texelFetch(cur_vertex, int(uint(int(round(v))) * p.width + uint(int(round(u)))));
  if (!(cv.w > 0.0) || c.z - cv.z > p.dist_threshold) return kNoRow;  // occluded (or no depth) now
  vec2 f = vec2(u, v) - vec2(q);
  // Bilinear intensity and bilinear central-difference gradient (continuous across pixel cells:
  // the first iteration samples exactly on the pixel grid).
  uint s = uint(q.y) * p.width + uint(q.x);
  vec3 Ig = mix(mix(texelFetch(cur_gradient, int(s)).xyz, texelFetch(cur_gradient, int(s + 1)).xyz, f.x),
                mix(texelFetch(cur_gradient, int(s + p.width)).xyz, texelFetch(cur_gradient, int(s + p.width + 1)).xyz, f.x), f.y);
  float r = Ig.x - Im, gx = Ig.y, gy = Ig.z;
  float iz = 1.0 / c.z;
  vec3 g_cam = vec3(gx * p.fx * iz, gy * p.fy * iz, -(gx * p.fx * c.x + gy * p.fy * c.y) * iz * iz);
  vec3 g = rotateVector(T, g_cam);
  float e = abs(r) / p.intensity_sigma;
  float w = p.rgb_weight * (SIGMA_A / p.intensity_sigma) * (SIGMA_A / p.intensity_sigma) * huber(e);
  return Row(-g, cross(g, vm.xyz), r, w);
}

// Row k of the checkerboard: pixel 2k, moved right by one on odd lines.
uint checkerPixel(uint k) { return 2u * k + ((2u * k / p.width) & 1u); }

void main() {
  Terms acc = zeroTerms();
  float T[12] = state.T_world_camera;
  uint n = p.width * p.height, stride = p.groups * gl_WorkGroupSize.x;
  // On the checkerboard (the width is even), row k is pixel 2k, moved right by one on odd lines;
  // doubled weights keep the system's scale. Both terms are thinned alike, so their balance
  // stays.
  bool checker = p.checkerboard != 0u;  // uniform
  uint half_rows = checker ? n / 2u : n;
  float row_weight = checker ? 2.0 : 1.0;
  // The rows come back with w = 0 where a test fails, and are accumulated outside any branch:
  // lavapipe turns every accumulator update inside divergent control flow into a masked
  // load-select-store, which made a terms pass markedly slower.
  for (uint k = gl_GlobalInvocationID.x; k < half_rows; k += stride) {
    Row icp = icpRow(checker ? checkerPixel(k) : k, T);
    accumulateTerm(acc, icp.j0, icp.j1, icp.r, row_weight * icp.w, false);
  }
  if (PHOTOMETRIC != 0u) {
    // A listed level has the checkerboard in its list already (track_select.comp).
    bool listed = p.rgb_count_slot != VKL_RGB_ALL_PIXELS;  // uniform
    uint m = listed ? rgb_count[p.rgb_count_slot] : half_rows;
    for (uint k = gl_GlobalInvocationID.x; k < m; k += stride) {
      Row rgb = rgbRow(listed ? texelFetch(rgb_pixels, int(k)).x : (checker ? checkerPixel(k) : k), T);
      accumulateTerm(acc, rgb.j0, rgb.j1, rgb.r, row_weight * rgb.w, true);
    }
  }
  acc.e.yw *= row_weight;  // rows counted as pixels: each stands for row_weight of them
  float s = workgroupTotal(acc);
  if (gl_LocalInvocationID.x < VKL_REDUCE_VALUES) partials[gl_WorkGroupID.x * VKL_REDUCE_STRIDE + gl_LocalInvocationID.x] = s;
}
