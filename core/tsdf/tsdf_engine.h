#pragma once
// A TSDF volume and its stages, run in a fixed order (InfiniTAM's ITMDenseMapper): per frame
// upload -> allocate blocks -> integrate, in one submission; then marching cubes once at the end.
#include <Eigen/Geometry>
#include <cstdint>

#include "core/gpu/context.h"
#include "core/tsdf/allocate.h"
#include "core/tsdf/depth_frame.h"
#include "core/tsdf/extract.h"
#include "core/tsdf/integrate.h"
#include "core/tsdf/tsdf_config.h"
#include "core/tsdf/volume.h"
#include "core/types/frame.h"
#include "core/types/mesh.h"

namespace vklabel::tsdf {

class TsdfEngine {
 public:
  // Throws vklabel::Error on a bad config (validate).
  TsdfEngine(const gpu::Context& ctx, const Intrinsics& K, const TsdfConfig& config);
  // The frame (depth metres, colour optional) at T_world_camera into the volume. GPU work is
  // labelled "tsdf integrate" for gpu::Profiler.
  void integrate(const Frame& frame, const Eigen::Isometry3d& T_world_camera);
  // The mesh of everything integrated so far (labelled "marching cubes").
  Mesh extractMesh() { return extractor_.run(volume_); }
  const TsdfVolume& volume() const { return volume_; }
  uint32_t frames() const { return frames_; }

 private:
  const gpu::Context& ctx_;
  TsdfVolume volume_;
  DepthFrame frame_;
  BlockAllocator allocator_;
  Integrator integrator_;
  MeshExtractor extractor_;
  uint32_t frames_ = 0;
};

}  // namespace vklabel::tsdf
