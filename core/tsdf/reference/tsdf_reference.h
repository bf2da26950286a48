#pragma once
// The TSDF stages on the CPU, step for step as the shaders do them in float (allocation along
// the band, projective integration, marching cubes with the same table), for the parity tests.
#include <Eigen/Geometry>

#include "core/tsdf/tsdf_config.h"
#include "core/tsdf/volume.h"
#include "core/types/frame.h"
#include "core/types/mesh.h"

namespace vklabel::tsdf::reference {

class ReferenceVolume {
 public:
  explicit ReferenceVolume(const TsdfConfig& config);
  // tsdf_allocate.comp, then tsdf_integrate.comp over the blocks the frame touched.
  void integrate(const Frame& frame, const Eigen::Isometry3d& T_world_camera);
  const BlockVoxels& blocks() const { return blocks_; }
  // mc_vertices.comp + mc_triangles.comp: the same surface, vertices in block order.
  Mesh extractMesh() const;

 private:
  TsdfConfig config_;
  BlockVoxels blocks_;
};

}  // namespace vklabel::tsdf::reference
