#pragma once
// Parameters of a sparse TSDF volume (docs/meshing.md): voxel size, truncation, sensor range,
// the voxel-block pool and an optional crop box.
#include <Eigen/Geometry>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "core/types/intrinsics.h"

namespace vklabel::tsdf {

// An oriented box: points p_world with min_m <= T_box_world * p_world <= max_m are kept.
// `--bounds` gives an axis-aligned box in the world frame; a caller cropping an object passes
// the table frame (T_box_world = T_world_table^-1).
struct CropBox {
  Eigen::Isometry3d T_box_world = Eigen::Isometry3d::Identity();
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
};

struct TsdfConfig {
  double voxel_m = 0.005;
  double truncation_m = 0.0;  // 0: four voxels (truncation())
  double min_depth_m = 0.1;
  double max_depth_m = 3.0;  // Open3D's depth_max default
  float max_weight = 128.0f;
  // Marching cubes takes a voxel as observed from this weight (frames) on: surface seen in
  // fewer frames is mostly noise at grazing angles and depth edges (Open3D's weight_threshold,
  // same default).
  float min_weight = 3.0f;
  // Voxel blocks (8^3 voxels, 4 KiB each) in the pool; the hash table has twice as many slots,
  // rounded up to a power of two.
  uint32_t max_blocks = 65536;
  std::optional<CropBox> crop;
  // The sensor's depth noise, sigma(z) = a + b (z - z0)^2 (Kinect v1: Nguyen, Izadi & Lovell,
  // 3DIMPVT 2012; vklabel synth's model). It sets the observations' weights and the truncation.
  double noise_a_m = 0.0012;
  double noise_b_per_m = 0.0019;
  double noise_z0_m = 0.4;
  // Each observation weighs (sigma(reference) / sigma(z))^2, its inverse variance relative to
  // this depth: a surface seen near and far takes its shape from the near views. 0: weight 1.
  double weight_reference_m = 1.0;
  // The truncation at depth z is max(truncation(), truncation_sigmas * sigma(z)): a band
  // narrower than the noise clamps the samples on both sides (behind the surface to one sigma
  // past it, sampleCounts in tsdf_common.glsl), a wider one carries each depth
  // edge further into the surface behind it; on the synthetic room the wider band measured worse
  // (docs/meshing.md), hence 0: the fixed truncation.
  double truncation_sigmas = 0.0;
  // Marching cubes skips voxels whose distance is known worse than this: the noise of their
  // observations averaged, 1 / sqrt(sum 1 / sigma_i^2), above max_sigma_m. Surface seen only from
  // far in few frames is left out (a wall at 3 m needs about 12 frames, a table at 1 m one).
  // 0: none (also when every frame weighs 1).
  double max_sigma_m = 0.004;
  // Behind the surface an observation's weight falls linearly from full at one voxel or 3 sigma
  // of the depth noise behind (whichever is more) to 0 at the truncation (after Voxblox's weight
  // drop-off, Oleynikova et al. IROS 2017): the band behind a surface seen from one side no
  // longer outweighs the free space other views see there, which grew lips on rims and
  // thickened thin walls (docs/meshing.md). Within 3 sigma behind is noise, weighed fully, or
  // the surface would move away from the camera.
  bool weight_dropoff = true;

  double truncation() const { return truncation_m > 0 ? truncation_m : 4.0 * voxel_m; }
  double depthSigma(double z_m) const { return noise_a_m + noise_b_per_m * (z_m - noise_z0_m) * (z_m - noise_z0_m); }
  // The widest truncation over the depth range (sigma grows away from z0, so at one end).
  double maxTruncation() const {
    double mu = truncation();
    for (double z : {min_depth_m, max_depth_m}) mu = std::max(mu, truncation_sigmas * depthSigma(z));
    return mu;
  }
  // Voxels up to max_depth_m take depth samples up to 3 sigma beyond it: were samples cut at
  // max_depth_m, a surface near it would keep only the samples the noise moved nearer, and
  // come out biased towards the camera.
  double sampleDepthLimit() const { return max_depth_m + 3.0 * depthSigma(max_depth_m); }
  // The weight (sum of (sigma(reference) / sigma_i)^2) that max_sigma_m asks for; 0: none.
  double minNoiseWeight() const {
    if (max_sigma_m <= 0.0 || weight_reference_m <= 0.0) return 0.0;
    const double r = depthSigma(weight_reference_m) / max_sigma_m;
    return r * r;
  }
  double blockSide() const { return 8.0 * voxel_m; }
};

// The pixel step of block allocation: the rays of neighbouring pixels meet the same blocks, so
// allocation walks every n-th pixel, n such that n pixels span at most half a block at the
// maximum depth (so no block a surface crosses is missed).
uint32_t allocationStride(const TsdfConfig& config, const Intrinsics& K);

// Throws vklabel::Error naming the option (--voxel, --truncation, --max-blocks, ...) and the
// valid range when a value is out of it.
void validate(const TsdfConfig& config);

// Hash slots for the config's pool: twice the blocks, rounded up to a power of two.
uint32_t hashSlots(const TsdfConfig& config);
// Bytes the volume allocates on the device for `config` (pool, hash table, block list).
size_t volumeBytes(const TsdfConfig& config);
// Bytes of the voxels of `blocks` blocks.
size_t voxelBytes(uint32_t blocks);

// "xmin,ymin,zmin,xmax,ymax,zmax" (metres, world frame) as an axis-aligned CropBox; throws,
// naming `option`, on anything else or on an empty box.
CropBox parseBounds(const std::string& text, const std::string& option = "--bounds");
// "a,b,z0" (metres) into config's depth noise model; throws, naming `option`, on anything else.
std::string depthNoiseText(const TsdfConfig& config);  // "a,b,z0", as parseDepthNoise reads it
void parseDepthNoise(const std::string& text, TsdfConfig* config, const std::string& option = "--depth-noise");

}  // namespace vklabel::tsdf
