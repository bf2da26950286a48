#include "core/tsdf/extract.h"

#include <algorithm>

#include "core/mesh/geometry.h"
#include "core/tsdf/mc_table.h"
#include "core/tsdf/shaders.h"
#include "core/types/error.h"

namespace vklabel::tsdf {

namespace L = layout;
using K = gpu::BindingKind;
using gpu::divUp;

namespace {

constexpr uint32_t kVerticesPerBlock = 128;  // a first guess; a larger surface re-runs with the counts

Eigen::Vector3f unpackColor(uint32_t c) {
  return Eigen::Vector3f(float(c & 0xff), float((c >> 8) & 0xff), float((c >> 16) & 0xff)) / 255.0f;
}

}  // namespace

MeshExtractor::MeshExtractor(const gpu::Context& ctx)
    : ctx_(ctx),
      rows_(ctx, {shaders::mc_rows_comp,
                  {K::StorageBuffer, K::TexelUint, K::StorageBuffer},
                  sizeof(L::ExtractParams),
                  {{VKL_SPEC_WORKGROUP_X, rowThreads(ctx)}, {VKL_SPEC_TSDF_BLOCKS, blocksPerGroup(ctx)}}}),
      vertices_(ctx, {shaders::mc_vertices_comp,
                      {K::StorageBuffer, K::StorageBuffer, K::StorageBuffer, K::TexelUint, K::TexelUint,
                       K::StorageBuffer, K::StorageBuffer, K::StorageBuffer, K::StorageBuffer},
                      sizeof(L::ExtractParams),
                      {{VKL_SPEC_WORKGROUP_X, rowThreads(ctx)}, {VKL_SPEC_TSDF_BLOCKS, blocksPerGroup(ctx)}}}),
      triangles_(ctx, {shaders::mc_triangles_comp,
                       {K::StorageBuffer, K::StorageBuffer, K::StorageBuffer, K::TexelUint, K::TexelUint, K::TexelUint,
                        K::StorageBuffer, K::StorageBuffer, K::StorageBuffer},
                       sizeof(L::ExtractParams),
                       {{VKL_SPEC_WORKGROUP_X, rowThreads(ctx)}, {VKL_SPEC_TSDF_BLOCKS, blocksPerGroup(ctx)}}}),
      blocks_per_group_(blocksPerGroup(ctx)) {
  const McTable& t = mcTable();
  table_ = gpu::Buffer<int32_t>(ctx, t.cases.size());
  table_.upload(t.cases);
}

void MeshExtractor::reserve(uint32_t blocks, uint32_t vertices, uint32_t triangles) {
  const size_t edges = size_t(blocks) * VKL_TSDF_BLOCK_VOXELS * 3;
  if (edge_vertex_.size() < edges) edge_vertex_ = gpu::Buffer<uint32_t>(ctx_, edges);
  if (block_has_vertex_.size() < blocks) block_has_vertex_ = gpu::Buffer<uint32_t>(ctx_, blocks);
  if (row_words_.size() < size_t(blocks) * VKL_TSDF_BLOCK_ROWS)
    row_words_ = gpu::Buffer<uint32_t>(ctx_, size_t(blocks) * VKL_TSDF_BLOCK_ROWS);
  if (mesh_vertices_.size() < vertices) mesh_vertices_ = gpu::Buffer<L::MeshVertex>(ctx_, vertices);
  if (triangle_indices_.size() < 3 * size_t(triangles)) triangle_indices_ = gpu::Buffer<uint32_t>(ctx_, 3 * size_t(triangles));
}

Mesh MeshExtractor::run(const TsdfVolume& v) {
  Mesh mesh;
  mesh.name = "tsdf";
  const uint32_t blocks = v.counts().blocks;
  if (blocks == 0) return mesh;
  uint32_t want_vertices = blocks * kVerticesPerBlock, want_triangles = 2 * want_vertices;
  uint32_t n_vertices = 0, n_triangles = 0;
  for (;;) {
    reserve(blocks, want_vertices, want_triangles);
    const L::ExtractParams p{blocks, uint32_t(mesh_vertices_.size()), uint32_t(triangle_indices_.size() / 3),
                             uint32_t(McTable::kMaxTriangles)};
    const uint32_t groups = divUp(blocks, blocks_per_group_);
    const uint32_t gx = std::min(groups, VKL_TSDF_GROUPS_X), gy = divUp(groups, VKL_TSDF_GROUPS_X);
    ctx_.submitAndWait([&](VkCommandBuffer cmd) {
      v.counters().recordFill(cmd, 0, VKL_TSDF_TRIANGLES + 1);
      rows_.dispatch(cmd, {v.params(), v.voxels(), row_words_}, p, gx, gy);
      gpu::computeBarrier(cmd);
      vertices_.dispatch(cmd,
                         {v.params(), v.hash(), v.blockKeys(), v.voxels(), row_words_, edge_vertex_, mesh_vertices_,
                          v.counters(), block_has_vertex_},
                         p, gx, gy);
      gpu::computeBarrier(cmd);
      triangles_.dispatch(cmd,
                          {v.params(), v.hash(), v.blockKeys(), row_words_, edge_vertex_, table_, triangle_indices_,
                           v.counters(), block_has_vertex_},
                          p, gx, gy);
      gpu::computeBarrier(cmd);
    }, "marching cubes");
    const auto c = v.counters().hostView();
    n_vertices = c[VKL_TSDF_VERTICES], n_triangles = c[VKL_TSDF_TRIANGLES];
    if (n_vertices <= p.vertex_capacity && n_triangles <= p.triangle_capacity) break;
    want_vertices = std::max(want_vertices, n_vertices), want_triangles = std::max(want_triangles, n_triangles);
  }
  if (n_triangles == 0) return mesh;
  const auto verts = mesh_vertices_.download(n_vertices);
  const auto tris = triangle_indices_.download(3 * size_t(n_triangles));
  // Vertices on edges that no complete cube uses (an unobserved corner) are left out.
  std::vector<uint32_t> remap(n_vertices, VKL_TSDF_EMPTY);
  mesh.triangles.resize(n_triangles);
  for (uint32_t t = 0; t < n_triangles; ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t i = tris[3 * size_t(t) + size_t(k)];
      VKL_CHECK(i < n_vertices) << "marching cubes: triangle " << t << " has no vertex on one of its edges";
      uint32_t& r = remap[i];
      if (r == VKL_TSDF_EMPTY) {
        r = uint32_t(mesh.positions.size());
        const L::MeshVertex& mv = verts[i];
        mesh.positions.emplace_back(mv.x, mv.y, mv.z);
        mesh.colors.push_back(unpackColor(mv.color));
      }
      mesh.triangles[t][k] = int(r);
    }
  }
  mesh::computeVertexNormals(mesh);
  return mesh;
}

}  // namespace vklabel::tsdf
