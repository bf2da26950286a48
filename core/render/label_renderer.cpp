// The label renderer: the stream of batches in flight and the graphics path (the full mode's
// silhouette pass with its finish and canvas passes, and the labels + depth mode's depth-tested
// draw). The compute rasteriser is in label_raster.cpp, reading batches back in label_batch.cpp.
#include "core/render/label_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <span>
#include <thread>

#include "core/mesh/geometry.h"
#include "core/render/detail/label_renderer_impl.h"
#include "core/render/layout.h"
#include "core/render/shaders.h"
#include "core/util/thread_pool.h"

namespace vklabel::render {

namespace L = render::layout;
using gpu::BindingKind;
using namespace detail;

Eigen::Vector4i detail::projectedRect(const GpuMesh& m, const Eigen::Isometry3d& T_co, const Intrinsics& K, int mx,
                                      int my, int cw, int ch, float near_m) {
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

LabelRenderer::Impl::Impl(const gpu::Context& ctx, const LabelRendererConfig& c, uint32_t cw, uint32_t ch)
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

bool LabelRenderer::Impl::computeRaster(const gpu::Context& ctx, LabelRaster r) {
  if (r == LabelRaster::Graphics) return false;
  const bool cpu = ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
  if (r == LabelRaster::Auto) return cpu && ctx.info().int64_atomics;
  VKL_CHECK(ctx.info().int64_atomics) << "device '" << ctx.info().name
                                      << "' lacks 64-bit buffer atomics, needed by the compute label rasteriser";
  return true;
}

// Only between streams: no batch in flight uses the working buffers then.
void LabelRenderer::Impl::reserve(const gpu::Context& ctx, uint32_t frames, uint32_t objects) {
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

void LabelRenderer::Impl::release(detail::LabelSlot& slot) {
  {
    std::lock_guard<std::mutex> lock(mutex);
    slot.held = false;
  }
  released.notify_all();
}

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

util::ThreadPool* LabelRenderer::Impl::hostPool(const LabelRendererConfig& c) {
  const uint32_t hardware = std::max(1u, std::thread::hardware_concurrency());
  const uint32_t threads = std::min(c.batch, c.host_threads ? c.host_threads : hardware);
  if (threads <= 1) return nullptr;
  if (!host_pool) host_pool = std::make_unique<util::ThreadPool>(threads);
  return host_pool.get();
}

namespace {

// fn(f) for the frames of a batch, on the host pool when there is one; returns when all are done.
void forEachFrame(util::ThreadPool* pool, uint32_t frames, const std::function<void(uint32_t)>& fn) {
  if (!pool || frames <= 1) {
    for (uint32_t f = 0; f < frames; ++f) fn(f);
    return;
  }
  for (uint32_t f = 0; f < frames; ++f) pool->submit([&fn, f] { fn(f); });
  pool->wait();
}

}  // namespace

std::vector<LabelFrame> LabelRenderer::render(const std::vector<Eigen::Isometry3d>& T_world_camera,
                                              const std::vector<RenderItem>& items,
                                              const std::vector<const ImageF32*>& sensor_depth, bool with_masks) {
  std::vector<LabelFrame> out(T_world_camera.size());
  // Unpacking labels and masks costs more CPU per frame than the GPU spends on it (on real GPUs),
  // so frames of a batch are assembled on several threads, before the batch's memory goes back.
  renderStream(T_world_camera, items, sensor_depth, with_masks, [&](std::shared_ptr<const LabelBatch> batch) {
    forEachFrame(impl_->hostPool(config_), batch->size(),
                 [&](uint32_t f) { out[batch->first() + f] = batch->frame(f); });
  });
  return out;
}

double LabelRenderer::lastGpuMs() const {
  double ms = 0.0;
  for (double stage : last_gpu_stages_ms_) ms += stage;
  return ms;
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
      const auto t = s.timer.read(kStages + 1);
      for (uint32_t i = 0; i < kStages; ++i) last_gpu_stages_ms_[i] += s.timer.elapsedMs(t, i, i + 1);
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
      s.has_depth = !full || config_.read_depth;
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
        if (s.has_depth) ensure(ctx_, s.depth, frames * npix);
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
          forEachFrame(m.hostPool(config_), frames,
                       [&](uint32_t f) { s.sensor.upload(sensor_depth[first + f]->data, f * npix); });
      }

      s.commands.submit([&](VkCommandBuffer cmd) {
        gpu::GpuTimer& timer = s.timer;
        // After the previous batch's use of the working buffers (submission order).
        gpu::computeBarrier(cmd);
        timer.reset(cmd);
        timer.mark(cmd, kUpload);
        if (m.raster) return m.recordRaster(cmd, s, config_, ids);  // the labels + depth mode on CPU devices
        if (full) {
          recordCopy(cmd, s.object_ids.handle(), m.object_ids.handle(), nobj * sizeof(uint32_t));
          recordCopy(cmd, s.rects.handle(), m.rects.handle(), size_t(frames) * nobj * 4 * sizeof(uint32_t));
          if (has_sensor) recordCopy(cmd, s.sensor.handle(), m.sensor.handle(), frames * npix * sizeof(float));
        }
        timer.mark(cmd, kClear);
        if (full) {
          m.object_depth.recordFill(cmd, VKL_LABEL_DEPTH_EMPTY);
          m.canvas_bits.recordFill(cmd, 0);
          m.masks.recordFill(cmd, 0);
          recordCopy(cmd, m.stats_init.handle(), m.stats.handle(), m.stats.size() * sizeof(uint32_t));
          gpu::computeBarrier(cmd);
        }
        timer.mark(cmd, kDraw);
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
          for (uint32_t mark = kFinish; mark <= kStages; ++mark) timer.mark(cmd, mark);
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
        timer.mark(cmd, kFinish);
        const L::LabelFinishParams fp{m.image_w, m.image_h, m.canvas_w, m.canvas_h, m.margin_x, m.margin_y, nobj,
                                      has_sensor ? 1u : 0u, config_.visibility_delta_m};
        m.finish.dispatch(cmd, {m.object_depth, m.sensor, m.object_ids, m.labels, m.depth, m.masks, m.stats, m.rects},
                          fp, gpu::divUp(wordsPerRow(m.image_w) * m.image_h, 64), frames);
        timer.mark(cmd, kCanvas);
        if (nobj)
          m.canvas.dispatch(cmd, {m.canvas_bits, m.stats, m.rects}, fp, gpu::divUp(max_box_words, 256), nobj, frames);
        gpu::computeBarrier(cmd);
        timer.mark(cmd, kReadback);
        recordCopy(cmd, m.labels.handle(), s.labels.handle(), frames * npix * sizeof(uint32_t));
        if (s.has_depth) recordCopy(cmd, m.depth.handle(), s.depth.handle(), frames * npix * sizeof(float));
        recordCopy(cmd, m.stats.handle(), s.stats.handle(), size_t(frames) * nobj * VKL_LABEL_STATS * sizeof(uint32_t));
        if (s.with_masks)
          recordCopy(cmd, m.masks.handle(), s.masks.handle(), size_t(frames) * nobj * 2 * mask_words * sizeof(uint32_t));
        gpu::computeBarrier(cmd);  // host reads
        timer.mark(cmd, kStages);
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

}  // namespace vklabel::render
