#include "core/tsdf/tsdf_config.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <charconv>
#include <cstdio>
#include <vector>

#include "core/tsdf/layout.h"
#include "core/types/error.h"

namespace vklabel::tsdf {

void validate(const TsdfConfig& c) {
  VKL_CHECK(c.voxel_m >= 0.0005 && c.voxel_m <= 0.5)
      << "--voxel " << c.voxel_m << ": expected a voxel size from 0.0005 to 0.5 m (e.g. 0.005 for 5 mm)";
  VKL_CHECK(c.truncation_m == 0.0 || (c.truncation_m >= c.voxel_m && c.truncation_m <= 64 * c.voxel_m))
      << "--truncation " << c.truncation_m << ": expected 1 to 64 voxels (" << c.voxel_m << " to "
      << 64 * c.voxel_m << " m), or 0 for four voxels";
  VKL_CHECK(c.min_depth_m >= 0.0 && c.max_depth_m > c.min_depth_m)
      << "--max-depth " << c.max_depth_m << ": expected more than the minimum depth " << c.min_depth_m << " m";
  VKL_CHECK(c.min_weight >= 1.0f && c.min_weight <= c.max_weight)
      << "--min-weight " << c.min_weight << ": expected 1 to " << c.max_weight << " frames";
  VKL_CHECK(c.max_weight >= 1.0f) << "max weight " << c.max_weight << ": expected at least 1";
  VKL_CHECK(c.max_blocks >= 1 && c.max_blocks <= (1u << 24))
      << "--max-blocks " << c.max_blocks << ": expected 1 to " << (1u << 24) << " blocks (4 KiB each)";
  VKL_CHECK(c.noise_a_m > 0.0 && c.noise_a_m <= 0.1 && c.noise_b_per_m >= 0.0 && c.noise_b_per_m <= 0.1)
      << "--depth-noise " << c.noise_a_m << "," << c.noise_b_per_m << "," << c.noise_z0_m
      << ": expected sigma(z) = a + b (z - z0)^2 with a in (0, 0.1] m and b in [0, 0.1] 1/m (Kinect v1: 0.0012,0.0019,0.4)";
  VKL_CHECK(c.weight_reference_m >= 0.0 && c.weight_reference_m <= 20.0)
      << "--weight-reference-depth " << c.weight_reference_m << ": expected 0 (every frame weighs 1) to 20 m";
  VKL_CHECK(c.truncation_sigmas >= 0.0 && c.truncation_sigmas <= 10.0)
      << "--truncation-sigmas " << c.truncation_sigmas << ": expected 0 (a fixed truncation) to 10";
  VKL_CHECK(c.max_sigma_m >= 0.0 && c.minNoiseWeight() <= c.max_weight)
      << "--max-sigma " << c.max_sigma_m << ": expected 0 (none) or at least "
      << c.depthSigma(c.weight_reference_m) / std::sqrt(double(c.max_weight))
      << " m (the noise at the weight reference depth over sqrt(max weight))";
  if (c.crop) {
    const auto& b = *c.crop;
    VKL_CHECK((b.max_m.array() > b.min_m.array()).all())
        << "--bounds: the box's max corner (" << b.max_m.transpose() << ") must exceed its min corner ("
        << b.min_m.transpose() << ") on every axis";
  }
}

uint32_t allocationStride(const TsdfConfig& c, const Intrinsics& K) {
  const double block_px = c.blockSide() * std::min(K.fx, K.fy) / c.max_depth_m;
  return uint32_t(std::clamp(std::floor(0.5 * block_px), 1.0, 8.0));
}

uint32_t hashSlots(const TsdfConfig& c) { return std::bit_ceil(2 * c.max_blocks); }

size_t voxelBytes(uint32_t blocks) { return size_t(blocks) * VKL_TSDF_BLOCK_VOXELS * sizeof(layout::Voxel); }

size_t volumeBytes(const TsdfConfig& c) {
  return voxelBytes(c.max_blocks) + size_t(c.max_blocks) * 2 * sizeof(uint32_t) +
         size_t(hashSlots(c)) * sizeof(layout::HashSlot);
}

namespace {

// `count` comma-separated numbers; throws naming `option` and `expected` (the format) otherwise.
std::vector<double> parseNumbers(const std::string& text, const std::string& option, size_t count,
                                 const char* expected) {
  std::vector<double> v;
  const char* p = text.data();
  const char* end = p + text.size();
  while (p < end) {
    double x = 0;
    const auto r = std::from_chars(p, end, x);
    VKL_CHECK(r.ec == std::errc()) << option << " '" << text << "': expected " << expected;
    v.push_back(x);
    p = r.ptr;
    if (p < end) {
      VKL_CHECK(*p == ',') << option << " '" << text << "': numbers are separated by commas";
      ++p;
    }
  }
  VKL_CHECK(v.size() == count) << option << " '" << text << "': expected " << expected << ", got " << v.size()
                               << " numbers";
  return v;
}

}  // namespace

std::string depthNoiseText(const TsdfConfig& c) {
  char text[96];
  std::snprintf(text, sizeof(text), "%g,%g,%g", c.noise_a_m, c.noise_b_per_m, c.noise_z0_m);
  return text;
}

void parseDepthNoise(const std::string& text, TsdfConfig* config, const std::string& option) {
  const std::vector<double> v =
      parseNumbers(text, option, 3, "three numbers a,b,z0 of sigma(z) = a + b (z - z0)^2 (metres; Kinect v1: 0.0012,0.0019,0.4)");
  config->noise_a_m = v[0];
  config->noise_b_per_m = v[1];
  config->noise_z0_m = v[2];
}

CropBox parseBounds(const std::string& text, const std::string& option) {
  const std::vector<double> v =
      parseNumbers(text, option, 6, "six numbers xmin,ymin,zmin,xmax,ymax,zmax (metres, world frame)");
  CropBox b;
  b.min_m = {v[0], v[1], v[2]};
  b.max_m = {v[3], v[4], v[5]};
  VKL_CHECK((b.max_m.array() > b.min_m.array()).all())
      << option << " '" << text << "': each max must exceed its min (xmin,ymin,zmin,xmax,ymax,zmax)";
  return b;
}

}  // namespace vklabel::tsdf
