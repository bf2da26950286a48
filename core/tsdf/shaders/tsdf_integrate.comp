#version 460
// TSDF integration (Curless & Levoy 1996; Newcombe et al. 2011, KinectFusion Eq. 6-7): each
// voxel of a listed block projects into the depth image (nearest pixel, centres at integer
// coordinates), takes the projective signed distance d - z, truncates it to [-mu, mu] (voxels
// further behind the surface than sampleCounts takes are left alone; mu grows with the depth
// noise at d) and averages it into the voxel, weighted by the inverse variance of the depth
// (relative to the reference depth) and, behind the surface, falling to 0 at -mu
// (dropoffFactor), up to max_weight; the colour of that pixel is averaged alike, and the voxel
// counts the frames that saw it.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "core/tsdf/layout.h"
#include "tsdf_common.glsl"

// A workgroup takes BLOCKS listed blocks, its invocations sharing each block's 512 voxels: a GPU
// runs a voxel per invocation (512 invocations, BLOCKS 1); a CPU device one SIMD-wide group per
// workgroup looping over voxels and blocks (Integrator), as each invocation and each workgroup
// has a fixed cost there (lavapipe).
layout(local_size_x_id = VKL_SPEC_WORKGROUP_X) in;
layout(constant_id = VKL_SPEC_TSDF_BLOCKS) const uint BLOCKS = 1u;
layout(constant_id = VKL_SPEC_VARIANT) const uint VARIANT = VKL_TSDF_UNCROPPED;
layout(std430, binding = 0) readonly buffer Volume { VolumeParams vol; };
layout(binding = 1) uniform samplerBuffer depth;    // metres, 0: none
layout(binding = 2) uniform usamplerBuffer colors;  // RGB8 per pixel
layout(std430, binding = 3) readonly buffer Slots { HashSlot slots[]; };
layout(std430, binding = 4) readonly buffer Visible { uint visible[]; };
// A voxel stored as one 64-bit word (Voxel in layout.h says why).
layout(std430, binding = 5) writeonly buffer Voxels { uint64_t voxels[]; };
layout(binding = 7) uniform usamplerBuffer voxels_in;  // the same pool read as texels (fetchVoxel)
layout(std430, binding = 6) readonly buffer Counters { uint counters[]; };
layout(push_constant) uniform Push { FrameParams p; };

// `params` is a copy of `vol`, read once per invocation: on CPU devices every storage-buffer load
// is a loop over the SIMD lanes, and handed to the per-voxel function the struct (37 fields) was
// copied at every voxel (docs/benchmarks.md, "integration's per-call copies").
VolumeParams params;
VoxelCodec codec;
float inv_truncation;  // divisions are slow on CPU devices
Crop crop;
Pose T_camera_world;

void integrateVoxel(uint block, ivec3 origin, ivec3 v) {
  vec3 q = vec3(origin + v) * params.voxel_m;
  if (VARIANT == VKL_TSDF_CROPPED && !insideCrop(crop, q)) return;
  vec3 c = transformPoint(T_camera_world, q);
  if (c.z <= 0.0 || c.z > params.max_depth_m) return;  // samples beyond still count (sampleDepthLimit)
  float iz = 1.0 / c.z;  // one division for both coordinates: divisions are slow on CPU devices
  int u = int(floor(p.fx * c.x * iz + p.cx + 0.5)), w = int(floor(p.fy * c.y * iz + p.cy + 0.5));
  if (u < 0 || w < 0 || u >= int(p.width) || w >= int(p.height)) return;
  int pix = w * int(p.width) + u;
  float d = texelFetch(depth, pix).x;
  if (!(d >= params.min_depth_m && d <= params.max_sample_depth_m)) return;
  float sigma = depthSigma(d, params.noise_a_m, params.noise_b_per_m, params.noise_z0_m);
  float mu = truncationAt(sigma, params.truncation_m, params.truncation_sigmas);
  float sdf = d - c.z;
  if (!sampleCounts(sdf, sigma, mu)) return;
  float tsdf = clamp(sdf, -mu, mu) * inv_truncation;
  float dropoff = params.dropoff_m > 0.0 ? max(params.dropoff_m, 3.0 * sigma) : 0.0;
  float wi = observationWeight(sigma, params.weight_sigma_m) * dropoffFactor(sdf, mu, dropoff);
  if (wi <= 0.0) return;
  uint i = block * VKL_TSDF_BLOCK_VOXELS + uint(v.x + 8 * (v.y + 8 * v.z));
  VoxelValue vox = fetchVoxel(voxels_in, i, codec);
  float w1 = vox.weight + wi, iw1 = 1.0 / w1;
  vox.tsdf = (vox.tsdf * vox.weight + tsdf * wi) * iw1;
  vec3 rgb = p.has_color != 0u ? unpackRgb8(texelFetch(colors, pix).x) : vec3(VKL_TSDF_NO_COLOR);
  uint seen = min((vox.color >> VKL_TSDF_COUNT_SHIFT) + 1u, 255u);
  vox.color = packRgb8((unpackRgb8(vox.color) * vox.weight + rgb * wi) * iw1) | (seen << VKL_TSDF_COUNT_SHIFT);
  vox.weight = min(w1, params.max_weight);
  uvec2 packed = packVoxel(vox, codec);
  voxels[i] = uint64_t(packed.x) | (uint64_t(packed.y) << 32);
}

void main() {
  params = vol;
  codec = codecOf(params);
  inv_truncation = 1.0 / params.truncation_m;
  crop = cropOf(params);
  T_camera_world = inversePose(poseOf(p.T_world_camera));
  uint listed = min(counters[VKL_TSDF_VISIBLE], params.capacity);
  uint first = BLOCKS * (gl_WorkGroupID.x + VKL_TSDF_GROUPS_X * gl_WorkGroupID.y);
  for (uint b = first; b < min(first + BLOCKS, listed); ++b) {
    HashSlot slot = slots[visible[b]];
    if (slot.block == VKL_TSDF_EMPTY) continue;  // the pool was full
    for (uint k = gl_LocalInvocationIndex; k < VKL_TSDF_BLOCK_VOXELS; k += gl_WorkGroupSize.x)
      integrateVoxel(slot.block, blockOfKey(slot.key) * int(VKL_TSDF_BLOCK_SIDE), ivec3(k & 7u, (k >> 3) & 7u, k >> 6));
  }
}
