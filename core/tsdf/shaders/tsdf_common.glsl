// Shared by the TSDF kernels: transforms, block keys and the hash lookup.

// A rigid transform from a 3x4 column-major array (push constants, VolumeParams), made once per
// invocation rather than at every voxel or ray step.
struct Pose {
  mat3 R;
  vec3 t;
};
Pose poseOf(float T[12]) {
  return Pose(mat3(T[0], T[1], T[2], T[3], T[4], T[5], T[6], T[7], T[8]), vec3(T[9], T[10], T[11]));
}
Pose inversePose(Pose T) { return Pose(transpose(T.R), -(transpose(T.R) * T.t)); }
vec3 transformPoint(Pose T, vec3 p) { return T.R * p + T.t; }

// VKL_TSDF_EMPTY when the block lies outside the key range.
uint blockKey(ivec3 b) {
  ivec3 k = b + VKL_TSDF_KEY_BIAS;
  if (any(lessThan(k, ivec3(0))) || any(greaterThanEqual(k, ivec3(1 << VKL_TSDF_KEY_BITS)))) return VKL_TSDF_EMPTY;
  return (uint(k.x) << (2 * VKL_TSDF_KEY_BITS)) | (uint(k.y) << VKL_TSDF_KEY_BITS) | uint(k.z);
}
ivec3 blockOfKey(uint key) {
  uint m = (1u << VKL_TSDF_KEY_BITS) - 1u;
  return ivec3(int(key >> (2 * VKL_TSDF_KEY_BITS)), int((key >> VKL_TSDF_KEY_BITS) & m), int(key & m)) -
         VKL_TSDF_KEY_BIAS;
}
// Teschner et al. 2003 spatial hash on the packed key (a multiplicative mix of its bits).
uint slotOfKey(uint key, uint mask) {
  uint h = key * 2654435761u;
  return (h ^ (h >> 15)) & mask;
}

// The crop box (VolumeParams::crop): world -> box transform and the box's corners, made once per
// invocation (cropOf): handing the whole VolumeParams to insideCrop at every voxel copied its 37
// fields each time on lavapipe.
struct Crop {
  bool on;
  Pose T_box_world;
  vec3 lo, hi;
};
Crop cropOf(VolumeParams vol) {
  return Crop(vol.crop != 0u, poseOf(vol.T_box_world), vec3(vol.box_min[0], vol.box_min[1], vol.box_min[2]),
              vec3(vol.box_max[0], vol.box_max[1], vol.box_max[2]));
}
bool insideCrop(Crop crop, vec3 p_world) {
  vec3 q = transformPoint(crop.T_box_world, p_world);
  return !crop.on || (all(greaterThanEqual(q, crop.lo)) && all(lessThanEqual(q, crop.hi)));
}

// The sensor model of TsdfConfig: depth noise, the truncation that covers it, and an
// observation's inverse-variance weight relative to the reference depth.
float depthSigma(float z, float a, float b, float z0) {
  float e = z - z0;
  return a + b * e * e;
}
float truncationAt(float sigma, float truncation_m, float sigmas) { return max(truncation_m, sigmas * sigma); }
// Behind the surface (sdf < -dropoff) the weight falls linearly to 0 at sdf = -mu.
// `dropoff` is at least 3 sigma of the depth noise: nearer the surface, behind is noise, and
// weighing it less would push the surface away from the camera.
float dropoffFactor(float sdf, float mu, float dropoff) {
  if (dropoff <= 0.0 || mu <= dropoff || sdf >= -dropoff) return 1.0;
  return (mu + sdf) / (mu - dropoff);
}
// Whether a sample at sdf counts: the truncation clamps both sides, and a voxel further behind
// the measured surface than mu plus one sigma of its noise is taken as occluded. A cut at -mu
// alone biases a noisy surface away from the camera, the mean of min(mu, s + n) over the
// samples above -mu being positive at s = 0; reaching further behind carries each silhouette
// further onto what stands behind it (docs/meshing.md, "The cut behind the surface"). Where the
// drop-off runs (3 sigma < mu) the weight is 0 past -mu anyway.
bool sampleCounts(float sdf, float sigma, float mu) { return sdf >= -mu - sigma; }
float observationWeight(float sigma, float reference_sigma) {
  if (reference_sigma <= 0.0) return 1.0;
  float r = reference_sigma / sigma;
  return r * r;
}

// A voxel's values (Voxel in layout.h holds them packed) and the scales of its 16-bit distance
// and weight (VolumeParams), read once per invocation.
struct VoxelValue {
  float tsdf;
  float weight;
  uint color;
};
struct VoxelCodec {
  float tsdf_per_step, steps_per_tsdf, weight_per_step, steps_per_weight;
};
VoxelCodec codecOf(VolumeParams vol) {
  return VoxelCodec(vol.tsdf_per_step, vol.steps_per_tsdf, vol.weight_per_step, vol.steps_per_weight);
}
// Rounding half up, clamped to the 16 bits (core/tsdf/voxel_codec.cpp does the same on the host).
uvec2 packVoxel(VoxelValue v, VoxelCodec c) {
  float d = clamp(floor(v.tsdf * c.steps_per_tsdf + 0.5), -VKL_TSDF_DISTANCE_STEPS, VKL_TSDF_DISTANCE_STEPS);
  float w = clamp(floor(v.weight * c.steps_per_weight + 0.5), 0.0, VKL_TSDF_WEIGHT_STEPS);
  return uvec2((uint(int(d)) & 0xffffu) | (uint(w) << 16), v.color);
}
VoxelValue unpackVoxel(uvec2 v, VoxelCodec c) {
  return VoxelValue(float(int(v.x << 16) >> 16) * c.tsdf_per_step, float(v.x >> 16) * c.weight_per_step, v.y);
}

// Voxel i of the pool read through a texel view of it (two uints a voxel): CPU devices fetch
// texels with vector code, where a storage-buffer load at a per-invocation index is a loop over
// the SIMD lanes (gpu::BindingKind).
VoxelValue fetchVoxel(usamplerBuffer pool, uint i, VoxelCodec c) {
  int t = int(2u * i);
  return unpackVoxel(uvec2(texelFetch(pool, t).x, texelFetch(pool, t + 1).x), c);
}

// Marching cubes takes a voxel seen in min_frames frames whose weight reaches min_noise_weight.
bool observedVoxel(VoxelValue x, float min_frames, float min_noise_weight) {
  return float(x.color >> VKL_TSDF_COUNT_SHIFT) >= min_frames && x.weight >= min_noise_weight;
}

uint packRgb8(vec3 c) {
  uvec3 u = uvec3(clamp(c + 0.5, vec3(0.0), vec3(255.0)));
  return u.r | (u.g << 8) | (u.b << 16);
}
vec3 unpackRgb8(uint c) { return vec3(float(c & 0xffu), float((c >> 8) & 0xffu), float((c >> 16) & 0xffu)); }
