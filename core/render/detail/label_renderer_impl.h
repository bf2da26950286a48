#pragma once
// Private to the label renderer's sources (label_renderer.cpp: the stream and the graphics path;
// label_raster.cpp: the compute rasteriser for CPU devices; label_batch.cpp: reading a batch's
// labels and statistics back): the GPU state they share.
#include <array>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "core/gpu/graphics.h"
#include "core/gpu/pipeline.h"
#include "core/gpu/timing.h"
#include "core/render/draw_items.h"
#include "core/render/label_renderer.h"
#include "core/render/raster_clusters.h"
#include "core/util/thread_pool.h"

namespace vklabel::render {

namespace detail {

struct GpuMesh {
  detail::MeshBuffers buffers;  // graphics: vertices xyz, packed
  gpu::Buffer<uint32_t> packed;  // compute rasteriser: detail::PackedMesh::words
  std::vector<detail::Cluster> clusters;
  Eigen::Matrix4d steps_to_object = Eigen::Matrix4d::Identity();  // packed 21-bit steps -> metres
  uint32_t triangles = 0;
  Eigen::Vector3d lo, hi;        // bounds in the object frame
  bool cull = false;            // closed and outward: drawn without back faces
};

inline bool culled(const GpuMesh& m) { return m.cull; }
inline bool twoSided(const GpuMesh& m) { return !m.cull; }

// The pipeline's front face is clockwise, which after the y-down projection are the faces
// turned away from the camera: culling FRONT drops those (checked by the culling test against
// two-sided rendering).
inline gpu::GraphicsPipelineDesc culledDesc(gpu::GraphicsPipelineDesc d) {
  d.cull = VK_CULL_MODE_FRONT_BIT;
  return d;
}

// Canvas rectangle (inclusive) covering the projection of the mesh's bounding box, or the
// whole canvas when the box reaches behind the near plane.
Eigen::Vector4i projectedRect(const GpuMesh& m, const Eigen::Isometry3d& T_co, const Intrinsics& K, int mx, int my,
                              int cw, int ch, float near_m);

inline uint32_t wordsPerRow(uint32_t width) { return (width + 31u) / 32u; }

// Grows a host-visible buffer of a slot; only called while no GPU work uses the slot.
template <typename T>
void ensure(const gpu::Context& ctx, gpu::Buffer<T>& b, size_t count) {
  if (b.size() < count) b = gpu::Buffer<T>(ctx, count, 0, gpu::Memory::HostVisible);
}

inline void recordCopy(VkCommandBuffer cmd, VkBuffer src, VkBuffer dst, VkDeviceSize bytes) {
  if (bytes == 0) return;
  const VkBufferCopy region{0, 0, bytes};
  vkCmdCopyBuffer(cmd, src, dst, 1, &region);
}

// One batch in flight: host-visible memory for its inputs (copied to the renderer's working
// buffers when its commands start) and its results (copied back when they end), its own
// command buffer, fence and timestamps, and what a LabelBatch needs to read the results.
struct LabelSlot {
  explicit LabelSlot(const gpu::Context& ctx) : commands(ctx), timer(ctx, LabelRenderer::kStages + 1) {}
  gpu::InFlightCommands commands;
  gpu::GpuTimer timer;
  gpu::Buffer<float> sensor, depth, poses;  // poses: T_camera_object rows for the compute rasteriser
  gpu::Buffer<uint32_t> object_ids, rects, labels, stats, masks;
  gpu::Buffer<uint32_t> work;  // compute rasteriser: cluster | frame << 22 per workgroup
  std::vector<uint32_t> work_first, work_count, work_cut;  // per object, in work: in front, then cut
  // Compute rasteriser, per frame of the slot: the rows [first, last] its last use may have
  // written, which the next use clears (the rest still holds the all-ones clear value).
  std::vector<std::array<uint32_t, 2>> dirty_rows;

  size_t first = 0;
  uint32_t frames = 0, image_w = 0, image_h = 0, margin_x = 0, margin_y = 0;
  bool full = false, with_masks = false, enlarged_canvas = false;
  bool has_depth = false;  // `depth` holds the rendered depth (LabelRendererConfig::read_depth in the full mode)
  bool keys = false;  // labels holds the compute rasteriser's 64-bit keys (see LabelView)
  std::vector<RenderItem> items;
  std::vector<Eigen::Isometry3d> T_co;  // [frame][object]
  // Guarded by the renderer's mutex. queued: taken by the stream (being filled, on the GPU, or
  // waiting to be handed out); held: handed out, some LabelBatch pointer is still alive.
  bool queued = false, held = false;
};

}  // namespace detail

struct LabelRenderer::Impl {
  uint32_t image_w, image_h, canvas_w, canvas_h, margin_x, margin_y;
  std::vector<detail::GpuMesh> meshes;
  gpu::RenderTarget target;
  gpu::GraphicsPipelineDesc draw_desc;
  gpu::GraphicsPipeline draw, draw_culled;
  gpu::ComputePipeline finish, canvas;
  // Labels + depth mode: attachments for object id and depth, with a depth test, as an atlas of
  // `tiles` frames stacked vertically: one render pass and one copy per attachment serve `tiles`
  // frames, instead of a pass, two copies and their barriers per frame (GPU time on real GPUs).
  uint32_t tiles = 1;
  std::optional<gpu::RenderTarget> ids_target;
  std::optional<gpu::GraphicsPipeline> ids_draw, ids_draw_culled;
  // ... or the compute rasteriser (LabelRaster::Compute), straight into the slot's memory:
  // for clusters in front of the near plane, and for those it may cut (clipping).
  std::optional<gpu::ComputePipeline> raster, raster_clip;
  // Working buffers of the full mode, device-local, sized for (batch frames) x (objects) and
  // grown on demand; every batch in flight uses them in turn (one queue, barriers between).
  uint32_t capacity_slots = 0, capacity_frames = 0;
  gpu::Buffer<uint32_t> object_depth, canvas_bits, masks, stats, stats_init, object_ids, labels, rects;
  gpu::Buffer<float> sensor, depth;
  // Batches in flight (at most config.in_flight), created as the stream first needs them.
  std::vector<std::unique_ptr<detail::LabelSlot>> slots;
  std::mutex mutex;  // slot states: consumers on other threads release batches
  // LabelRendererConfig::host_threads, made on first use; null while that is one thread.
  std::unique_ptr<util::ThreadPool> host_pool;
  util::ThreadPool* hostPool(const LabelRendererConfig& c);
  std::condition_variable released;

  Impl(const gpu::Context& ctx, const LabelRendererConfig& c, uint32_t cw, uint32_t ch);

  static bool computeRaster(const gpu::Context& ctx, LabelRaster r);

  // Compute rasteriser, per batch: the slot's key memory, the poses as texels, per object the
  // clusters that may show a pixel (the dispatches' workgroups: those in front of the near plane
  // first, then those it may cut), and the rows each frame must clear before drawing (those its
  // last use drew into; all of them in new memory) in clear_rows. The host vectors are reused
  // from batch to batch (one thread records).
  std::vector<std::array<uint32_t, 2>> clear_rows;
  std::vector<float> raster_poses;
  std::vector<uint32_t> raster_work, raster_cut;
  void prepareRaster(const gpu::Context& ctx, const LabelRendererConfig& c, detail::LabelSlot& s, size_t batch_pixels);
  // Records the compute rasteriser's work for the slot prepareRaster filled: the rows to clear,
  // then per object one dispatch over its clusters and the batch's frames, into the slot's keys.
  void recordRaster(VkCommandBuffer cmd, detail::LabelSlot& s, const LabelRendererConfig& c,
                    const std::vector<uint32_t>& ids);

  // Only between streams: no batch in flight uses the working buffers then.
  void reserve(const gpu::Context& ctx, uint32_t frames, uint32_t objects);
  void release(detail::LabelSlot& slot);
};

}  // namespace vklabel::render
