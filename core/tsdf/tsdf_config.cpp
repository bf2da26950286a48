#include "core/tsdf/tsdf_config.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <charconv>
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
      << "--max-blocks " << c.max_blocks << ": expected 1 to " << (1u << 24) << " blocks (6 KiB each)";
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

size_t volumeBytes(const TsdfConfig& c) {
  return size_t(c.max_blocks) * (VKL_TSDF_BLOCK_VOXELS * sizeof(layout::Voxel) + 2 * sizeof(uint32_t)) +
         size_t(hashSlots(c)) * sizeof(layout::HashSlot);
}

CropBox parseBounds(const std::string& text, const std::string& option) {
  std::vector<double> v;
  const char* p = text.data();
  const char* end = p + text.size();
  while (p < end) {
    double x = 0;
    const auto r = std::from_chars(p, end, x);
    VKL_CHECK(r.ec == std::errc()) << option << " '" << text
                                   << "': expected six numbers xmin,ymin,zmin,xmax,ymax,zmax (metres, world frame)";
    v.push_back(x);
    p = r.ptr;
    if (p < end) {
      VKL_CHECK(*p == ',') << option << " '" << text << "': numbers are separated by commas";
      ++p;
    }
  }
  VKL_CHECK(v.size() == 6) << option << " '" << text << "': expected six numbers xmin,ymin,zmin,xmax,ymax,zmax, got "
                           << v.size();
  CropBox b;
  b.min_m = {v[0], v[1], v[2]};
  b.max_m = {v[3], v[4], v[5]};
  VKL_CHECK((b.max_m.array() > b.min_m.array()).all())
      << option << " '" << text << "': each max must exceed its min (xmin,ymin,zmin,xmax,ymax,zmax)";
  return b;
}

}  // namespace vklabel::tsdf
