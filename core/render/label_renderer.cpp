#include "core/render/label_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <span>
#include <thread>

#include "core/gpu/graphics.h"
#include "core/gpu/pipeline.h"
#include "core/gpu/timing.h"
#include "core/mesh/geometry.h"
#include "core/render/draw_items.h"
#include "core/render/raster_clusters.h"
#include "core/render/layout.h"
#include "core/render/shaders.h"

namespace vklabel::render {

namespace L = render::layout;
using gpu::BindingKind;

namespace {

struct GpuMesh {
  detail::MeshBuffers buffers;  // graphics: vertices xyz, packed
  gpu::Buffer<uint32_t> packed;  // compute rasteriser: detail::PackedMesh::words
  std::vector<detail::Cluster> clusters;
  Eigen::Matrix4d steps_to_object = Eigen::Matrix4d::Identity();  // packed 21-bit steps -> metres
  uint32_t triangles = 0;
  Eigen::Vector3d lo, hi;        // bounds in the object frame
  bool cull = false;            // closed and outward: drawn without back faces
};

bool culled(const GpuMesh& m) { return m.cull; }
bool twoSided(const GpuMesh& m) { return !m.cull; }

// The pipeline's front face is clockwise, which after the y-down projection are the faces
// turned away from the camera: culling FRONT drops those (checked by the culling test against
// two-sided rendering).
gpu::GraphicsPipelineDesc culledDesc(gpu::GraphicsPipelineDesc d) {
  d.cull = VK_CULL_MODE_FRONT_BIT;
  return d;
}

// Canvas rectangle (inclusive) covering the projection of the mesh's bounding box, or the
// whole canvas when the box reaches behind the near plane.
Eigen::Vector4i projectedRect(const GpuMesh& m, const Eigen::Isometry3d& T_co, const Intrinsics& K, int mx, int my,
                              int cw, int ch, float near_m) {
  double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d c((i & 1) ? m.hi.x() : m.lo.x(), (i & 2) ? m.hi.y() : m.lo.y(), (i & 4) ? m.hi.z() : m.lo.z());
    const Eigen::Vector3d p = T_co * c;
    if (p.z() < near_m) return {0, 0, cw - 1, ch - 1};
    const double u = K.fx * p.x() / p.z() + K.cx + mx, v = K.fy * p.y() / p.z() + K.cy + my;
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  auto clampi = [](double x, int hi) { return int(std::clamp(x, 0.0, double(hi))); };
  return {clampi(std::floor(u0) - 1, cw - 1), clampi(std::floor(v0) - 1, ch - 1), clampi(std::ceil(u1) + 1, cw - 1),
          clampi(std::ceil(v1) + 1, ch - 1)};
}

uint32_t wordsPerRow(uint32_t width) { return (width + 31u) / 32u; }

void unpackMask(const uint32_t* words, int w, int h, ImageGray8& out) {
  out = ImageGray8(w, h, 0);
  const uint32_t wpr = wordsPerRow(uint32_t(w));
  for (int v = 0; v < h; ++v)
    for (uint32_t k = 0; k < wpr; ++k) {
      uint32_t bits = words[size_t(v) * wpr + k];
      while (bits) {
        const int b = __builtin_ctz(bits);
        bits &= bits - 1;
        out.at(int(k * 32 + b), v) = 1;
      }
    }
}

std::array<int, 4> toBox(const uint32_t* box, int offset_x, int offset_y) {
  if (box[0] == 0xffffffffu) return {-1, -1, -1, -1};
  return {int(box[0]) - offset_x, int(box[1]) - offset_y, int(box[2]) - int(box[0]), int(box[3]) - int(box[1])};
}

// Grows a host-visible buffer of a slot; only called while no GPU work uses the slot.
template <typename T>
void ensure(const gpu::Context& ctx, gpu::Buffer<T>& b, size_t count) {
  if (b.size() < count) b = gpu::Buffer<T>(ctx, count, 0, gpu::Memory::HostVisible);
}

void recordCopy(VkCommandBuffer cmd, VkBuffer src, VkBuffer dst, VkDeviceSize bytes) {
  if (bytes == 0) return;
  const VkBufferCopy region{0, 0, bytes};
  vkCmdCopyBuffer(cmd, src, dst, 1, &region);
}

}  // namespace

namespace detail {

// One batch in flight: host-visible memory for its inputs (copied to the renderer's working
// buffers when its commands start) and its results (copied back when they end), its own
// command buffer, fence and timestamps, and what a LabelBatch needs to read the results.
struct LabelSlot {
  explicit LabelSlot(const gpu::Context& ctx) : commands(ctx), timer(ctx, 5) {}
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
  bool keys = false;  // labels holds the compute rasteriser's 64-bit keys (see LabelView)
  std::vector<RenderItem> items;
  std::vector<Eigen::Isometry3d> T_co;  // [frame][object]
  // Guarded by the renderer's mutex. queued: taken by the stream (being filled, on the GPU, or
  // waiting to be handed out); held: handed out, some LabelBatch pointer is still alive.
  bool queued = false, held = false;
};

}  // namespace detail

size_t LabelBatch::first() const { return slot_.first; }
uint32_t LabelBatch::size() const { return slot_.frames; }

LabelView LabelBatch::view(uint32_t f) const {
  const detail::LabelSlot& s = slot_;
  VKL_CHECK(f < s.frames) << "label batch: frame " << f << " of " << s.frames;
  const size_t npix = size_t(s.image_w) * s.image_h;
  const int w = int(s.image_w), h = int(s.image_h);
  if (s.keys) return {w, h, reinterpret_cast<const uint64_t*>(s.labels.hostView().data()) + f * npix};
  return {w, h, s.labels.hostView().data() + f * npix, s.depth.hostView().data() + f * npix};
}

LabelFrame LabelBatch::frame(uint32_t f) const {
  const detail::LabelSlot& s = slot_;
  const LabelView v = view(f);
  const size_t npix = size_t(v.width) * v.height;
  LabelFrame lf;
  lf.class_ids = ImageU16(v.width, v.height);
  lf.instance_ids = ImageU16(v.width, v.height);
  lf.depth = ImageF32(v.width, v.height);
  for (size_t i = 0; i < npix; ++i) {
    const uint32_t id = v.id(i);
    lf.class_ids.data[i] = LabelView::classId(id);
    lf.instance_ids.data[i] = LabelView::instanceId(id);
    lf.depth.data[i] = v.depth(i);
  }
  if (!s.full) return lf;
  const size_t nobj = s.items.size();
  const size_t mask_words = size_t(wordsPerRow(s.image_w)) * s.image_h;
  for (size_t k = 0; k < nobj; ++k) {
    const size_t slot = f * nobj + k;
    const uint32_t* st = s.stats.hostView().data() + slot * VKL_LABEL_STATS;
    ObjectLabel o;
    o.class_id = s.items[k].class_id;
    o.instance_id = s.items[k].instance_id;
    o.T_camera_object = s.T_co[slot];
    o.px_count_image = st[VKL_LABEL_STAT_COUNT_IMAGE];
    o.px_count_all = s.enlarged_canvas ? st[VKL_LABEL_STAT_COUNT_ALL] : o.px_count_image;
    o.px_count_valid = st[VKL_LABEL_STAT_COUNT_VALID];
    o.px_count_visib = st[VKL_LABEL_STAT_COUNT_VISIB];
    o.visib_fract = o.px_count_all ? double(o.px_count_visib) / o.px_count_all : 0.0;
    o.bbox_obj = toBox(st + VKL_LABEL_STAT_OBJ_BOX, int(s.margin_x), int(s.margin_y));
    o.bbox_visib = toBox(st + VKL_LABEL_STAT_VIS_BOX, 0, 0);
    if (s.with_masks) {
      const uint32_t* words = s.masks.hostView().data() + slot * 2 * mask_words;
      unpackMask(words, v.width, v.height, o.mask);
      unpackMask(words + mask_words, v.width, v.height, o.mask_visib);
    }
    lf.objects.push_back(std::move(o));
  }
  return lf;
}

struct LabelRenderer::Impl {
  uint32_t image_w, image_h, canvas_w, canvas_h, margin_x, margin_y;
  std::vector<GpuMesh> meshes;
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
  std::condition_variable released;

  Impl(const gpu::Context& ctx, const LabelRendererConfig& c, uint32_t cw, uint32_t ch)
      : image_w(uint32_t(c.intrinsics.width)),
        image_h(uint32_t(c.intrinsics.height)),
        canvas_w(cw),
        canvas_h(ch),
        margin_x((cw - image_w) / 2),
        margin_y((ch - image_h) / 2),
        target(ctx, cw, ch, {}),
        draw_desc{.vertex_shader = shaders::label_vert,
                  .fragment_shader = shaders::label_frag,
                  .vertex_stride = 3 * sizeof(float),
                  .attributes = {{0, VK_FORMAT_R32G32B32_SFLOAT, 0}},
                  .bindings = {BindingKind::StorageBuffer, BindingKind::StorageBuffer},
                  .push_constant_bytes = sizeof(L::LabelDrawParams)},
        draw(ctx, target, draw_desc),
        draw_culled(ctx, target, culledDesc(draw_desc)),
        finish(ctx, {.shader = shaders::label_finish_comp,
                     .bindings = {BindingKind::TexelUint, BindingKind::TexelFloat, BindingKind::TexelUint,
                                  BindingKind::StorageBuffer, BindingKind::StorageBuffer, BindingKind::StorageBuffer,
                                  BindingKind::StorageBuffer, BindingKind::TexelUvec4},
                     .push_constant_bytes = sizeof(L::LabelFinishParams)}),
        canvas(ctx, {.shader = shaders::label_canvas_comp,
                     .bindings = {BindingKind::TexelUint, BindingKind::StorageBuffer, BindingKind::TexelUvec4},
                     .push_constant_bytes = sizeof(L::LabelFinishParams)}) {
    if (c.mode == LabelMode::LabelsDepth && computeRaster(ctx, c.raster)) {
      for (const uint32_t clip : {0u, 1u})
        (clip ? raster_clip : raster)
            .emplace(ctx, gpu::ComputePipelineDesc{
                              .shader = shaders::label_raster_comp,
                              .bindings = {BindingKind::TexelUvec4, BindingKind::TexelVec4, BindingKind::TexelUint,
                                           BindingKind::StorageBuffer},
                              .push_constant_bytes = sizeof(L::LabelRasterParams),
                              .spec_constants = {{VKL_SPEC_VARIANT, clip}}});
    } else if (c.mode == LabelMode::LabelsDepth) {
      tiles = std::clamp(ctx.limits().maxImageDimension2D / image_h, 1u, c.batch);
      if (c.frames_per_pass) tiles = std::min(tiles, c.frames_per_pass);
      ids_target.emplace(ctx, image_w, image_h * tiles,
                         std::vector<VkFormat>{VK_FORMAT_R32_UINT, VK_FORMAT_R32_SFLOAT}, VK_FORMAT_D32_SFLOAT);
      const gpu::GraphicsPipelineDesc ids_desc{.vertex_shader = shaders::label_vert,
                                               .fragment_shader = shaders::label_ids_frag,
                                               .vertex_stride = 3 * sizeof(float),
                                               .attributes = {{0, VK_FORMAT_R32G32B32_SFLOAT, 0}},
                                               .push_constant_bytes = sizeof(L::LabelDrawParams),
                                               .depth_test = true};
      ids_draw.emplace(ctx, *ids_target, ids_desc);
      ids_draw_culled.emplace(ctx, *ids_target, culledDesc(ids_desc));
    }
  }

  static bool computeRaster(const gpu::Context& ctx, LabelRaster r) {
    if (r == LabelRaster::Graphics) return false;
    const bool cpu = ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
    if (r == LabelRaster::Auto) return cpu && ctx.info().int64_atomics;
    VKL_CHECK(ctx.info().int64_atomics) << "device '" << ctx.info().name
                                        << "' lacks 64-bit buffer atomics, needed by the compute label rasteriser";
    return true;
  }

  // Compute rasteriser, per batch: the slot's key memory, the poses as texels, per object the
  // clusters that may show a pixel (the dispatches' workgroups: those in front of the near plane
  // first, then those it may cut), and the rows each frame must clear before drawing (those its
  // last use drew into; all of them in new memory) in clear_rows. The host vectors are reused
  // from batch to batch (one thread records).
  std::vector<std::array<uint32_t, 2>> clear_rows;
  std::vector<float> raster_poses;
  std::vector<uint32_t> raster_work, raster_cut;
  void prepareRaster(const gpu::Context& ctx, const LabelRendererConfig& c, detail::LabelSlot& s, size_t batch_pixels) {
    const uint32_t frames = s.frames, nobj = uint32_t(s.items.size());
    const size_t label_count = s.labels.size();
    ensure(ctx, s.labels, batch_pixels * 2);  // a uint64 key per pixel
    if (s.labels.size() != label_count) s.dirty_rows.clear();
    s.dirty_rows.resize(std::max<size_t>(s.dirty_rows.size(), frames), {0u, image_h - 1});
    clear_rows.assign(s.dirty_rows.begin(), s.dirty_rows.begin() + frames);
    for (uint32_t f = 0; f < frames; ++f) {
      uint32_t r0 = image_h, r1 = 0;  // rows the objects' projected boxes cover
      for (uint32_t k = 0; k < nobj; ++k) {
        const Eigen::Vector4i r = projectedRect(meshes[s.items[k].mesh], s.T_co[size_t(f) * nobj + k], c.intrinsics,
                                                0, 0, int(image_w), int(image_h), c.near_m);
        r0 = std::min(r0, uint32_t(r[1])), r1 = std::max(r1, uint32_t(r[3]));
      }
      s.dirty_rows[f] = {r0, r1};
    }
    if (nobj == 0) return;
    std::vector<float>& poses = raster_poses;
    poses.resize(s.T_co.size() * 12);
    for (size_t o = 0; o < s.T_co.size(); ++o) {
      // Steps to metres, then object to camera.
      const Eigen::Matrix<float, 3, 4, Eigen::RowMajor> T =
          (s.T_co[o].matrix() * meshes[s.items[o % nobj].mesh].steps_to_object).topRows<3>().cast<float>();
      std::copy(T.data(), T.data() + 12, poses.begin() + ptrdiff_t(o * 12));
    }
    ensure(ctx, s.poses, poses.size());
    s.poses.upload(poses);
    std::vector<uint32_t>& work = raster_work;
    std::vector<uint32_t>& cut = raster_cut;
    work.clear();
    s.work_first.assign(nobj, 0);
    s.work_count.assign(nobj, 0);
    s.work_cut.assign(nobj, 0);
    for (uint32_t k = 0; k < nobj; ++k) {
      const GpuMesh& mesh = meshes[s.items[k].mesh];
      s.work_first[k] = uint32_t(work.size());
      cut.clear();
      for (uint32_t f = 0; f < frames; ++f)
        for (uint32_t cl = 0; cl < mesh.clusters.size(); ++cl) {
          const auto seen =
              detail::clusterView(mesh.clusters[cl], s.T_co[size_t(f) * nobj + k], c.intrinsics, c.near_m, mesh.cull);
          if (seen != detail::ClusterView::Hidden)
            (seen == detail::ClusterView::InFront ? work : cut).push_back(cl | f << 22);
        }
      s.work_count[k] = uint32_t(work.size()) - s.work_first[k];
      s.work_cut[k] = uint32_t(cut.size());
      work.insert(work.end(), cut.begin(), cut.end());
    }
    ensure(ctx, s.work, std::max<size_t>(work.size(), 1));
    if (!work.empty()) s.work.upload(work);
  }

  // Only between streams: no batch in flight uses the working buffers then.
  void reserve(const gpu::Context& ctx, uint32_t frames, uint32_t objects) {
    const uint32_t slots_needed = frames * std::max(objects, 1u);
    if (slots_needed <= capacity_slots && frames <= capacity_frames) return;
    capacity_slots = std::max(slots_needed, capacity_slots);
    capacity_frames = std::max(frames, capacity_frames);
    const size_t npix = size_t(image_w) * image_h;
    object_depth = gpu::Buffer<uint32_t>(ctx, capacity_slots * npix);
    canvas_bits = gpu::Buffer<uint32_t>(ctx, size_t(capacity_slots) * wordsPerRow(canvas_w) * canvas_h);
    masks = gpu::Buffer<uint32_t>(ctx, size_t(capacity_slots) * 2 * wordsPerRow(image_w) * image_h);
    stats = gpu::Buffer<uint32_t>(ctx, size_t(capacity_slots) * VKL_LABEL_STATS);
    std::vector<uint32_t> init(size_t(capacity_slots) * VKL_LABEL_STATS, 0u);
    for (uint32_t s = 0; s < capacity_slots; ++s) {
      uint32_t* st = init.data() + size_t(s) * VKL_LABEL_STATS;
      st[VKL_LABEL_STAT_OBJ_BOX] = st[VKL_LABEL_STAT_OBJ_BOX + 1] = 0xffffffffu;
      st[VKL_LABEL_STAT_VIS_BOX] = st[VKL_LABEL_STAT_VIS_BOX + 1] = 0xffffffffu;
    }
    stats_init = gpu::Buffer<uint32_t>(ctx, init.size());
    stats_init.upload(init);
    object_ids = gpu::Buffer<uint32_t>(ctx, capacity_slots);
    rects = gpu::Buffer<uint32_t>(ctx, size_t(capacity_slots) * 4);
    labels = gpu::Buffer<uint32_t>(ctx, capacity_frames * npix);
    sensor = gpu::Buffer<float>(ctx, capacity_frames * npix);
    depth = gpu::Buffer<float>(ctx, capacity_frames * npix);
  }

  void release(detail::LabelSlot& slot) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      slot.held = false;
    }
    released.notify_all();
  }
};

// A work item of the compute rasteriser: cluster | frame << 22 (one workgroup each).
constexpr uint32_t kMaxClusters = 1u << 22, kMaxRasterFrames = 1u << 10;

uint32_t detail::fullModeBatch(uint32_t batch, uint32_t objects, size_t texels_per_object, size_t max_texels) {
  if (objects == 0) return batch;
  const size_t per_frame = size_t(objects) * texels_per_object;
  VKL_CHECK(per_frame <= max_texels) << "label renderer: " << objects << " objects need " << per_frame
                                     << " texels per frame in the full mode; the device reads at most " << max_texels;
  return uint32_t(std::clamp<size_t>(max_texels / per_frame, 1, batch));
}

LabelRenderer::LabelRenderer(const gpu::Context& ctx, const LabelRendererConfig& config)
    : ctx_(ctx), config_(config) {
  const Intrinsics& K = config.intrinsics;
  VKL_CHECK(K.width > 0 && K.height > 0 && K.fx > 0 && K.fy > 0)
      << "label renderer: invalid intrinsics " << K.width << "x" << K.height << " fx " << K.fx << " fy " << K.fy;
  VKL_CHECK(config.batch >= 1) << "label renderer: batch must be >= 1";
  VKL_CHECK(config.in_flight >= 1) << "label renderer: in_flight must be >= 1";
  VkPhysicalDeviceFeatures f;
  vkGetPhysicalDeviceFeatures(ctx.physicalDevice(), &f);
  VKL_CHECK(f.fragmentStoresAndAtomics)
      << "device '" << ctx.info().name << "' lacks fragmentStoresAndAtomics, needed by the label rasteriser";
  const uint32_t scale = config.enlarged_canvas && config.mode == LabelMode::Full ? 3 : 1;
  impl_ = std::make_unique<Impl>(ctx, config, uint32_t(K.width) * scale, uint32_t(K.height) * scale);
  VKL_CHECK(!impl_->raster || config.batch <= kMaxRasterFrames)
      << "label renderer: the compute rasteriser takes batches of at most " << kMaxRasterFrames << " frames, got "
      << config.batch;
}

LabelRenderer::~LabelRenderer() = default;

uint32_t LabelRenderer::addMesh(const Mesh& mesh) {
  VKL_CHECK(!mesh.triangles.empty()) << "mesh '" << mesh.name << "' has no triangles";
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      VKL_CHECK(t[k] >= 0 && size_t(t[k]) < mesh.positions.size())
          << "mesh '" << mesh.name << "': triangle index " << t[k] << " out of range";
  GpuMesh g;
  g.cull = config_.cull_closed_meshes && mesh::isClosedAndOutward(mesh);
  g.triangles = uint32_t(mesh.triangles.size());
  if (impl_->raster) {
    detail::PackedMesh packed = detail::packMesh(mesh);
    VKL_CHECK(packed.clusters.size() <= kMaxClusters)
        << "mesh '" << mesh.name << "' has " << mesh.triangles.size() << " triangles; the compute label rasteriser takes "
        << kMaxClusters * detail::kClusterTriangles;
    g.packed = gpu::Buffer<uint32_t>(ctx_, packed.words.size());
    g.packed.upload(packed.words);
    g.clusters = std::move(packed.clusters);
    g.lo = packed.lo, g.hi = packed.hi;
    g.steps_to_object.topLeftCorner<3, 3>() = ((packed.hi - packed.lo) / double(detail::kPackedMax)).asDiagonal();
    g.steps_to_object.topRightCorner<3, 1>() = packed.lo;
  } else {
    g.lo = g.hi = mesh.positions.front().cast<double>();
    for (const auto& p : mesh.positions) g.lo = g.lo.cwiseMin(p.cast<double>()), g.hi = g.hi.cwiseMax(p.cast<double>());
    std::vector<float> v;
    v.reserve(mesh.positions.size() * 3);
    for (const auto& p : mesh.positions) v.insert(v.end(), {p.x(), p.y(), p.z()});
    std::vector<uint32_t> idx;
    idx.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles) idx.insert(idx.end(), {uint32_t(t[0]), uint32_t(t[1]), uint32_t(t[2])});
    g.buffers.vertices = gpu::Buffer<float>(ctx_, v.size(), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    g.buffers.vertices.upload(v);
    g.buffers.indices = gpu::Buffer<uint32_t>(ctx_, idx.size(), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    g.buffers.indices.upload(idx);
    g.buffers.index_count = uint32_t(idx.size());
  }
  impl_->meshes.push_back(std::move(g));
  return uint32_t(impl_->meshes.size() - 1);
}

LabelFrame LabelRenderer::renderOne(const Eigen::Isometry3d& T_world_camera, const std::vector<RenderItem>& items,
                                    const ImageF32* sensor_depth, bool with_masks) {
  std::vector<const ImageF32*> sensors;
  if (sensor_depth) sensors.push_back(sensor_depth);
  return std::move(render({T_world_camera}, items, sensors, with_masks).front());
}

std::vector<LabelFrame> LabelRenderer::render(const std::vector<Eigen::Isometry3d>& T_world_camera,
                                              const std::vector<RenderItem>& items,
                                              const std::vector<const ImageF32*>& sensor_depth, bool with_masks) {
  std::vector<LabelFrame> out(T_world_camera.size());
  // Unpacking labels and masks costs more CPU per frame than the GPU spends on it (on real GPUs),
  // so frames of a batch are assembled on several threads.
  const uint32_t max_threads =
      config_.unpack_threads ? config_.unpack_threads : std::max(1u, std::thread::hardware_concurrency());
  renderStream(T_world_camera, items, sensor_depth, with_masks, [&](std::shared_ptr<const LabelBatch> batch) {
    const uint32_t frames = batch->size(), threads = std::min(frames, max_threads);
    auto assemble = [&](uint32_t f) { out[batch->first() + f] = batch->frame(f); };
    if (threads <= 1) {
      for (uint32_t f = 0; f < frames; ++f) assemble(f);
      return;
    }
    // assemble() only allocates and copies; an allocation failure ends the worker with the
    // exception, which is rethrown here once every worker has stopped.
    std::vector<std::exception_ptr> errors(threads);
    std::vector<std::thread> workers;
    for (uint32_t t = 0; t < threads; ++t)
      workers.emplace_back([&, t] {
        try {
          for (uint32_t f = t; f < frames; f += threads) assemble(f);
        } catch (...) {
          errors[t] = std::current_exception();
        }
      });
    for (auto& w : workers) w.join();
    for (const auto& e : errors)
      if (e) std::rethrow_exception(e);
  });
  return out;
}

void LabelRenderer::renderStream(const std::vector<Eigen::Isometry3d>& T_world_camera,
                                 const std::vector<RenderItem>& items,
                                 const std::vector<const ImageF32*>& sensor_depth, bool with_masks,
                                 const BatchConsumer& consume) {
  Impl& m = *impl_;
  const uint32_t nobj = uint32_t(items.size());
  const size_t npix = size_t(m.image_w) * m.image_h;
  const size_t mask_words = size_t(wordsPerRow(m.image_w)) * m.image_h;
  const bool full = config_.mode == LabelMode::Full;
  const bool has_sensor = full && !sensor_depth.empty();  // labels + depth mode: no sensor test
  VKL_CHECK(sensor_depth.empty() || sensor_depth.size() == T_world_camera.size())
      << "label renderer: " << sensor_depth.size() << " sensor depth images for " << T_world_camera.size()
      << " frames";
  for (const auto& it : items)
    VKL_CHECK(it.mesh < m.meshes.size()) << "label renderer: mesh id " << it.mesh << " was never added";
  for (size_t i = 0; i < (has_sensor ? sensor_depth.size() : 0); ++i) {
    const ImageF32* s = sensor_depth[i];
    VKL_CHECK(s && uint32_t(s->width) == m.image_w && uint32_t(s->height) == m.image_h)
        << "label renderer: sensor depth of frame " << i << " is " << (s ? s->width : 0) << "x"
        << (s ? s->height : 0) << ", expected " << m.image_w << "x" << m.image_h;
  }
  const uint32_t batch =
      full ? detail::fullModeBatch(config_.batch, nobj, std::max(npix, size_t(wordsPerRow(m.canvas_w)) * m.canvas_h),
                                   ctx_.limits().maxTexelBufferElements)
           : config_.batch;
  if (full) m.reserve(ctx_, uint32_t(std::min<size_t>(batch, T_world_camera.size())), nobj);
  std::vector<uint32_t> ids(nobj);
  for (uint32_t k = 0; k < nobj; ++k) ids[k] = uint32_t(items[k].class_id) | (uint32_t(items[k].instance_id) << 16);
  last_gpu_stages_ms_ = {};
  last_stream_times_ = {};
  using Clock = std::chrono::steady_clock;
  auto addSince = [](double& ms, Clock::time_point t0) {
    ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  };

  std::deque<detail::LabelSlot*> queued;  // submitted, in frame order, not yet handed out
  auto deliver = [&] {
    detail::LabelSlot& s = *queued.front();
    const auto t_wait = Clock::now();
    s.commands.wait();
    addSince(last_stream_times_.gpu_wait_ms, t_wait);
    if (s.timer.supported()) {
      const auto t = s.timer.read(5);
      for (int i = 0; i < 4; ++i) last_gpu_stages_ms_[size_t(i)] += s.timer.elapsedMs(t, uint32_t(i), uint32_t(i) + 1);
    }
    {
      std::lock_guard<std::mutex> lock(m.mutex);
      s.queued = false;
      s.held = true;
    }
    queued.pop_front();
    const auto t_consume = Clock::now();
    consume(std::shared_ptr<const LabelBatch>(new LabelBatch(s), [&m, &s](const LabelBatch* b) {
      delete b;
      m.release(s);
    }));
    addSince(last_stream_times_.consume_ms, t_consume);
  };
  // A slot free of GPU work and of consumers. When there is none, hands out the oldest batch in
  // flight (its consumers free it later), or waits for a consumer to release one.
  auto acquire = [&]() -> detail::LabelSlot& {
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(m.mutex);
        for (auto& s : m.slots)
          if (!s->queued && !s->held) {
            s->queued = true;
            return *s;
          }
        if (m.slots.size() < config_.in_flight) {
          m.slots.push_back(std::make_unique<detail::LabelSlot>(ctx_));
          m.slots.back()->queued = true;
          return *m.slots.back();
        }
        if (queued.empty()) {
          const auto t_wait = Clock::now();
          m.released.wait(lock);
          addSince(last_stream_times_.slot_wait_ms, t_wait);
          continue;
        }
      }
      deliver();
    }
  };

  try {
    for (size_t first = 0; first < T_world_camera.size(); first += batch) {
      detail::LabelSlot& s = acquire();
      queued.push_back(&s);
      const auto t_record = Clock::now();
      const uint32_t frames = uint32_t(std::min<size_t>(batch, T_world_camera.size() - first));
      s.first = first;
      s.frames = frames;
      s.image_w = m.image_w;
      s.image_h = m.image_h;
      s.margin_x = m.margin_x;
      s.margin_y = m.margin_y;
      s.full = full;
      s.with_masks = full && with_masks && nobj;
      s.enlarged_canvas = config_.enlarged_canvas;
      s.keys = m.raster.has_value();
      s.items = items;
      // T_camera_object per frame and object.
      s.T_co.resize(size_t(frames) * nobj);
      for (uint32_t f = 0; f < frames; ++f)
        for (uint32_t k = 0; k < nobj; ++k)
          s.T_co[size_t(f) * nobj + k] = T_world_camera[first + f].inverse() * items[k].T_world_object;
      if (s.keys) {
        m.prepareRaster(ctx_, config_, s, frames * npix);  // m.clear_rows: rows to clear per frame
      } else {
        ensure(ctx_, s.labels, frames * npix);
        ensure(ctx_, s.depth, frames * npix);
      }
      if (full) {
        ensure(ctx_, s.object_ids, nobj);
        ensure(ctx_, s.rects, size_t(frames) * nobj * 4);
        ensure(ctx_, s.stats, size_t(frames) * nobj * VKL_LABEL_STATS);
        if (s.with_masks) ensure(ctx_, s.masks, size_t(frames) * nobj * 2 * mask_words);
        if (has_sensor) ensure(ctx_, s.sensor, frames * npix);
      }

      const Intrinsics& K = config_.intrinsics;
      uint32_t max_box_words = 0;  // canvas words in the largest box: the canvas pass's threads per slot
      if (full) {
        if (nobj) s.object_ids.upload(ids);
        std::vector<uint32_t> rects(size_t(frames) * nobj * 4);
        for (size_t o = 0; o < size_t(frames) * nobj; ++o) {
          const Eigen::Vector4i r = projectedRect(m.meshes[items[o % nobj].mesh], s.T_co[o], K, int(m.margin_x),
                                                  int(m.margin_y), int(m.canvas_w), int(m.canvas_h), config_.near_m);
          for (int c = 0; c < 4; ++c) rects[o * 4 + size_t(c)] = uint32_t(r[c]);
          max_box_words = std::max(max_box_words, uint32_t(r[2] / 32 - r[0] / 32 + 1) * uint32_t(r[3] - r[1] + 1));
        }
        if (!rects.empty()) s.rects.upload(rects);
        if (has_sensor)
          for (uint32_t f = 0; f < frames; ++f) s.sensor.upload(sensor_depth[first + f]->data, f * npix);
      }

      s.commands.submit([&](VkCommandBuffer cmd) {
        gpu::GpuTimer& timer = s.timer;
        // After the previous batch's use of the working buffers (submission order).
        gpu::computeBarrier(cmd);
        timer.reset(cmd);
        timer.mark(cmd, 0);
        if (full) {
          recordCopy(cmd, s.object_ids.handle(), m.object_ids.handle(), nobj * sizeof(uint32_t));
          recordCopy(cmd, s.rects.handle(), m.rects.handle(), size_t(frames) * nobj * 4 * sizeof(uint32_t));
          if (has_sensor) recordCopy(cmd, s.sensor.handle(), m.sensor.handle(), frames * npix * sizeof(float));
          m.object_depth.recordFill(cmd, VKL_LABEL_DEPTH_EMPTY);
          m.canvas_bits.recordFill(cmd, 0);
          m.masks.recordFill(cmd, 0);
          recordCopy(cmd, m.stats_init.handle(), m.stats.handle(), m.stats.size() * sizeof(uint32_t));
          gpu::computeBarrier(cmd);
        }
        if (m.raster) {
          const VkDeviceSize row_bytes = VkDeviceSize(m.image_w) * sizeof(uint64_t);
          for (uint32_t f = 0; f < frames; ++f)
            if (const auto& rows = m.clear_rows[f]; rows[0] <= rows[1])
              vkCmdFillBuffer(cmd, s.labels.handle(), (VkDeviceSize(f) * m.image_h + rows[0]) * row_bytes,
                              VkDeviceSize(rows[1] - rows[0] + 1) * row_bytes, ~0u);
          gpu::computeBarrier(cmd);
        }
        timer.mark(cmd, 1);
        auto params = [&](uint32_t f) {
          return [&, f](size_t k, const GpuMesh&) {
            L::LabelDrawParams p{};
            p.fx = float(K.fx);
            p.fy = float(K.fy);
            p.cx = float(K.cx) + float(m.margin_x);
            p.cy = float(K.cy) + float(m.margin_y);
            p.canvas_width = m.canvas_w;
            p.canvas_height = m.canvas_h;
            p.margin_x = m.margin_x;
            p.margin_y = m.margin_y;
            p.image_width = m.image_w;
            p.image_height = m.image_h;
            p.object_slot = f * nobj + uint32_t(k);
            p.near_m = config_.near_m;
            p.object_id = ids[k];
            return p;
          };
        };
        const std::span<const Eigen::Isometry3d> all_T_co(s.T_co);
        const bool any_culled = std::any_of(items.begin(), items.end(), [&](const RenderItem& it) { return m.meshes[it.mesh].cull; });
        const bool any_two_sided = std::any_of(items.begin(), items.end(), [&](const RenderItem& it) { return !m.meshes[it.mesh].cull; });
        if (m.raster) {
          // Per object one dispatch over its triangles and the batch's frames, into the slot's keys.
          for (uint32_t k = 0; k < nobj; ++k) {
            const GpuMesh& mesh = m.meshes[items[k].mesh];
            L::LabelRasterParams p{float(K.fx),       float(K.fy),       float(K.cx), float(K.cy),
                                   float(1.0 / K.fx), float(1.0 / K.fy), m.image_w,   m.image_h,
                                   config_.near_m,    k,                 nobj,        ids[k],
                                   mesh.triangles,    mesh.cull ? 1u : 0u, s.work_first[k]};
            if (s.work_count[k]) m.raster->dispatch(cmd, {mesh.packed, s.poses, s.work, s.labels}, p, s.work_count[k]);
            p.work_first += s.work_count[k];
            if (s.work_cut[k]) m.raster_clip->dispatch(cmd, {mesh.packed, s.poses, s.work, s.labels}, p, s.work_cut[k]);
          }
          gpu::computeBarrier(cmd);  // host reads
          timer.mark(cmd, 2);
          timer.mark(cmd, 3);
          timer.mark(cmd, 4);
          return;
        }
        if (!full) {
          // Per group of `tiles` frames: one pass, frame f drawn with the depth test into its own
          // rows (viewport and scissor), then both attachments copied into the slot at once (the
          // atlas rows are the slot's [frame][row] layout).
          for (uint32_t group = 0; group < frames; group += m.tiles) {
            const uint32_t n = std::min(m.tiles, frames - group);
            m.ids_target->begin(cmd);
            for (const bool cull : {true, false}) {
              if (!(cull ? any_culled : any_two_sided)) continue;
              const gpu::GraphicsPipeline& pipeline = cull ? *m.ids_draw_culled : *m.ids_draw;
              pipeline.bind(cmd, {});
              for (uint32_t t = 0; t < n; ++t) {
                const VkViewport vp{0.0f, float(t * m.image_h), float(m.image_w), float(m.image_h), 0.0f, 1.0f};
                const VkRect2D sc{{0, int32_t(t * m.image_h)}, {m.image_w, m.image_h}};
                vkCmdSetViewport(cmd, 0, 1, &vp);
                vkCmdSetScissor(cmd, 0, 1, &sc);
                const uint32_t f = group + t;
                detail::drawItems(cmd, pipeline, items, m.meshes, all_T_co.subspan(size_t(f) * nobj, nobj), params(f),
                                  cull ? culled : twoSided);
              }
            }
            m.ids_target->end(cmd);
            const VkDeviceSize offset = VkDeviceSize(group) * npix * sizeof(uint32_t);
            m.ids_target->color(0).recordCopyTo(cmd, s.labels.handle(), offset, n * m.image_h);
            m.ids_target->color(1).recordCopyTo(cmd, s.depth.handle(), offset, n * m.image_h);
            gpu::computeBarrier(cmd);  // the copies finish before the next group's pass clears; host reads
          }
          timer.mark(cmd, 2);
          timer.mark(cmd, 3);
          timer.mark(cmd, 4);
          return;
        }
        // One pass for the whole batch: with no attachments, each draw only writes its own slot of
        // the storage buffers, so frames need no pass (and no barrier) of their own.
        m.target.begin(cmd);
        for (const bool cull : {true, false}) {
          if (!(cull ? any_culled : any_two_sided)) continue;
          const gpu::GraphicsPipeline& pipeline = cull ? m.draw_culled : m.draw;
          pipeline.bind(cmd, {m.object_depth, m.canvas_bits});
          for (uint32_t f = 0; f < frames; ++f)
            detail::drawItems(cmd, pipeline, items, m.meshes, all_T_co.subspan(size_t(f) * nobj, nobj), params(f),
                              cull ? culled : twoSided);
        }
        m.target.end(cmd);
        gpu::computeBarrier(cmd);
        timer.mark(cmd, 2);
        const L::LabelFinishParams fp{m.image_w, m.image_h, m.canvas_w, m.canvas_h, m.margin_x, m.margin_y, nobj,
                                      has_sensor ? 1u : 0u, config_.visibility_delta_m};
        m.finish.dispatch(cmd, {m.object_depth, m.sensor, m.object_ids, m.labels, m.depth, m.masks, m.stats, m.rects},
                          fp, gpu::divUp(wordsPerRow(m.image_w) * m.image_h, 64), frames);
        timer.mark(cmd, 3);
        if (nobj)
          m.canvas.dispatch(cmd, {m.canvas_bits, m.stats, m.rects}, fp, gpu::divUp(max_box_words, 256), nobj, frames);
        gpu::computeBarrier(cmd);
        timer.mark(cmd, 4);
        recordCopy(cmd, m.labels.handle(), s.labels.handle(), frames * npix * sizeof(uint32_t));
        recordCopy(cmd, m.depth.handle(), s.depth.handle(), frames * npix * sizeof(float));
        recordCopy(cmd, m.stats.handle(), s.stats.handle(), size_t(frames) * nobj * VKL_LABEL_STATS * sizeof(uint32_t));
        if (s.with_masks)
          recordCopy(cmd, m.masks.handle(), s.masks.handle(), size_t(frames) * nobj * 2 * mask_words * sizeof(uint32_t));
        gpu::computeBarrier(cmd);  // host reads
      });
      addSince(last_stream_times_.record_ms, t_record);
    }
    while (!queued.empty()) deliver();
  } catch (...) {
    // The GPU may still write into the slots in flight: wait for it before they are reused.
    for (detail::LabelSlot* s : queued) {
      s->commands.wait();
      std::lock_guard<std::mutex> lock(m.mutex);
      s->queued = false;
    }
    throw;
  }
}

std::array<uint8_t, 3> labelColor(uint32_t id) {
  if (id == 0) return {0, 0, 0};
  // Golden-angle hues: neighbouring ids get clearly different colours.
  const double h = std::fmod(double(id) * 137.508, 360.0) / 60.0;
  const double s = 0.85, v = 0.95;
  const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), mval = v - c;
  double r = 0, g = 0, b = 0;
  switch (int(h)) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  return {uint8_t((r + mval) * 255 + 0.5), uint8_t((g + mval) * 255 + 0.5), uint8_t((b + mval) * 255 + 0.5)};
}

ImageRgb8 colorLabels(const ImageU16& ids, const ImageRgb8* rgb) {
  VKL_CHECK(!rgb || (rgb->width == ids.width && rgb->height == ids.height))
      << "colorLabels: camera image " << rgb->width << "x" << rgb->height << " vs labels " << ids.width << "x"
      << ids.height;
  ImageRgb8 out(ids.width, ids.height);
  for (int v = 0; v < ids.height; ++v)
    for (int u = 0; u < ids.width; ++u) {
      const uint16_t id = ids.at(u, v);
      const auto c = labelColor(id);
      for (int ch = 0; ch < 3; ++ch) {
        const int base = rgb ? rgb->at(u, v, ch) : 0;
        out.at(u, v, ch) = id == 0 ? uint8_t(base) : uint8_t(rgb ? (base + c[ch] + 1) / 2 : c[ch]);
      }
    }
  return out;
}

}  // namespace vklabel::render
