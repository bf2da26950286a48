#pragma once
// Stage 3: the volume's zero crossing as a triangle mesh, by marching cubes on the device
// (mc_rows.comp, mc_vertices.comp, mc_triangles.comp): vertices shared between cubes, so the mesh is welded
// as it comes; vertex colours from the voxels. Vertices and triangles come in no fixed order
// (atomic append): nothing downstream relies on it.
#include <cstdint>

#include "core/gpu/pipeline.h"
#include "core/tsdf/volume.h"
#include "core/types/mesh.h"

namespace vklabel::tsdf {

class MeshExtractor {
 public:
  explicit MeshExtractor(const gpu::Context& ctx);
  // In: volume. Out: the mesh in world metres (positions, colours, area-weighted normals,
  // triangles counter-clockwise seen from free space), without unreferenced vertices.
  Mesh run(const TsdfVolume& volume);

 private:
  // Sizes the output for `vertices` and `triangles` (grows only).
  void reserve(uint32_t blocks, uint32_t vertices, uint32_t triangles);
  const gpu::Context& ctx_;
  gpu::ComputePipeline rows_, vertices_, triangles_;
  gpu::Buffer<int32_t> table_;
  gpu::Buffer<uint32_t> row_words_, edge_vertex_, triangle_indices_, block_has_vertex_;
  gpu::Buffer<layout::MeshVertex> mesh_vertices_;
  uint32_t blocks_per_group_;
};

}  // namespace vklabel::tsdf
