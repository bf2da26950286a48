#version 460
// Block allocation (Niessner et al. 2013, Sec. 4.1): each depth pixel walks its ray through the
// truncation band [d - mu(d), d + mu(d)], cut at the depth cutoff (voxels beyond it take no sample),
// and inserts the blocks it meets into the hash table, listing
// each block once per frame for integration. Insertion by compare-and-swap on the key; the pool
// index is assigned later (tsdf_assign.comp), so no slot is ever read half-written.
#extension GL_GOOGLE_include_directive : require
#include "core/tsdf/layout.h"
#include "tsdf_common.glsl"

layout(local_size_x = 16, local_size_y = 16) in;
layout(std430, binding = 0) readonly buffer Volume { VolumeParams vol; };
layout(binding = 1) uniform samplerBuffer depth;  // metres, 0: none
layout(std430, binding = 2) coherent buffer Slots { HashSlot slots[]; };
layout(std430, binding = 3) writeonly buffer Visible { uint visible[]; };
layout(std430, binding = 4) coherent buffer Counters { uint counters[]; };
layout(push_constant) uniform Push { FrameParams p; };

void touch(uint key, uint hash_mask, uint capacity) {
  uint s = slotOfKey(key, hash_mask);
  for (uint probe = 0u; probe <= hash_mask; ++probe) {
    uint k = slots[s].key;
    if (k == VKL_TSDF_EMPTY) k = atomicCompSwap(slots[s].key, VKL_TSDF_EMPTY, key);
    if (k == VKL_TSDF_EMPTY || k == key) {
      // A plain read first: most samples meet a block another pixel already listed, and an
      // atomic on a contended slot costs far more than a load.
      if (slots[s].frame != p.frame && atomicExchange(slots[s].frame, p.frame) != p.frame) {
        uint i = atomicAdd(counters[VKL_TSDF_VISIBLE], 1u);
        if (i < capacity) visible[i] = s;
        else atomicAdd(counters[VKL_TSDF_VISIBLE_DROPPED], 1u);
      }
      return;
    }
    s = (s + 1u) & hash_mask;
  }
  atomicAdd(counters[VKL_TSDF_HASH_FULL], 1u);
}

void main() {
  VolumeParams params = vol;  // read once: on CPU devices each storage-buffer load is a loop over the lanes
  Crop crop = cropOf(params);
  Pose T_world_camera = poseOf(p.T_world_camera);
  uvec2 px = gl_GlobalInvocationID.xy * p.alloc_stride;
  if (px.x >= p.width || px.y >= p.height) return;
  float d = texelFetch(depth, int(px.y * p.width + px.x)).x;
  if (!(d >= params.min_depth_m && d <= params.max_sample_depth_m)) return;
  vec3 ray = vec3((float(px.x) - p.cx) / p.fx, (float(px.y) - p.cy) / p.fy, 1.0);  // per metre of depth
  float block_m = params.voxel_m * float(VKL_TSDF_BLOCK_SIDE);
  // Steps of two voxels: a block is 8 voxels wide, so no block the band crosses is stepped over
  // by more than a corner.
  float step_m = 2.0 * params.voxel_m;
  float mu = truncationAt(depthSigma(d, params.noise_a_m, params.noise_b_per_m, params.noise_z0_m), params.truncation_m,
                          params.truncation_sigmas);
  float near = max(d - mu, 0.0), far = min(d + mu, params.max_depth_m);
  int steps = int(ceil((far - near) / step_m));
  uint last = VKL_TSDF_EMPTY;
  for (int i = 0; i <= steps; ++i) {
    float z = min(near + float(i) * step_m, far);
    vec3 q = transformPoint(T_world_camera, ray * z);
    if (!insideCrop(crop, q)) continue;
    uint key = blockKey(ivec3(floor(q / block_m)));
    if (key == VKL_TSDF_EMPTY) {
      atomicAdd(counters[VKL_TSDF_OUT_OF_RANGE], 1u);
      continue;
    }
    if (key != last) touch(key, params.hash_mask, params.capacity);
    last = key;
  }
}
