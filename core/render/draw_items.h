#pragma once
// The per-object draw loop of the label and shaded renderers and of the GUI's views: for each item
// the renderer fills its push constants, the item's transform goes in as a float column-major 4x4,
// then the item's mesh is bound and drawn.
#include <Eigen/Geometry>
#include <algorithm>
#include <span>
#include <type_traits>
#include <vector>

#include "core/gpu/buffer.h"
#include "core/gpu/graphics.h"

namespace vklabel::render::detail {

// One uploaded mesh: vertices at binding 0 (the pipeline's layout) and a uint32 triangle list.
struct MeshBuffers {
  gpu::Buffer<float> vertices;
  gpu::Buffer<uint32_t> indices;
  uint32_t index_count = 0;
};

// Device-local copies of a mesh's vertices (in the pipeline's layout) and triangle list.
inline MeshBuffers uploadMeshBuffers(const gpu::Context& ctx, const std::vector<float>& vertices,
                                     const std::vector<uint32_t>& indices) {
  MeshBuffers b;
  b.vertices = gpu::Buffer<float>(ctx, vertices.size(), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
  b.vertices.upload(vertices);
  b.indices = gpu::Buffer<uint32_t>(ctx, indices.size(), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  b.indices.upload(indices);
  b.index_count = uint32_t(indices.size());
  return b;
}

// items[k].mesh indexes meshes (each with a MeshBuffers `buffers`); params(k, mesh) returns item
// k's push constants, whose float[16] field `transform` gets T[k] (column-major). With `keep`, only
// the items whose mesh it accepts are drawn (k stays the item's index).
template <typename Item, typename Mesh, typename Params, typename ParamsFn>
void drawItems(VkCommandBuffer cmd, const gpu::GraphicsPipeline& pipeline, const std::vector<Item>& items,
               const std::vector<Mesh>& meshes, std::span<const Eigen::Isometry3d> T, float (Params::*transform)[16],
               ParamsFn&& params, bool (*keep)(const Mesh&) = nullptr) {
  for (size_t k = 0; k < items.size(); ++k) {
    const Mesh& mesh = meshes[items[k].mesh];
    if (keep && !keep(mesh)) continue;
    Params p = params(k, mesh);
    const Eigen::Matrix4f M = T[k].matrix().cast<float>();
    std::copy(M.data(), M.data() + 16, p.*transform);
    pipeline.pushConstants(cmd, p);
    const VkDeviceSize zero = 0;
    const VkBuffer vb = mesh.buffers.vertices.handle();
    vkCmdBindVertexBuffers(cmd, 0, 1, &vb, &zero);
    vkCmdBindIndexBuffer(cmd, mesh.buffers.indices.handle(), 0, VK_INDEX_TYPE_UINT32);
    vkCmdDrawIndexed(cmd, mesh.buffers.index_count, 1, 0, 0, 0);
  }
}

// The label and shaded renderers' draws: T_camera_object goes into the push constants' field of
// that name.
template <typename Item, typename Mesh, typename ParamsFn>
void drawItems(VkCommandBuffer cmd, const gpu::GraphicsPipeline& pipeline, const std::vector<Item>& items,
               const std::vector<Mesh>& meshes, std::span<const Eigen::Isometry3d> T_camera_object,
               ParamsFn&& params, bool (*keep)(const Mesh&) = nullptr) {
  using Params = std::invoke_result_t<ParamsFn&, size_t, const Mesh&>;
  drawItems(cmd, pipeline, items, meshes, T_camera_object, &Params::T_camera_object, params, keep);
}

}  // namespace vklabel::render::detail
