#pragma once
// Headless label rasteriser (Vulkan graphics pipeline, no window, no colour attachments; the
// labels + depth mode also has a compute rasteriser for CPU devices, see LabelRaster).
// For every frame and object it renders, in one pass, the object's amodal silhouette and
// nearest depth; a compute pass then derives the class/instance label images, the rendered
// depth, per-object visible masks (bop_toolkit's rule against the sensor depth, so unmodelled
// occluders such as a hand are not labelled) and per-object statistics in BOP's terms.
#include <Eigen/Geometry>
#include <array>
#include <cassert>
#include <cstdint>
#include <bit>
#include <functional>
#include <memory>
#include <vector>

#include "core/gpu/buffer.h"
#include "core/gpu/context.h"
#include "core/types/image.h"
#include "core/types/intrinsics.h"
#include "core/types/labels.h"
#include "core/types/mesh.h"

namespace vklabel::render {

// Full: everything below (BOP mode). LabelsDepth: only class/instance ids and the rendered depth
// of the nearest object (what pyrender's segmentation render gives), by a depth-tested draw into
// attachments or the compute rasteriser (LabelRaster); LabelFrame::objects stays empty and
// sensor depth is not used.
enum class LabelMode { Full, LabelsDepth };

// How the labels + depth mode rasterises. Graphics: the depth-tested draw above. Compute: one
// compute invocation per triangle (label_raster.comp), for CPU devices, where the graphics
// front end (vertex processing, set-up, binning) runs on one thread while a compute dispatch
// uses every core. Same coverage rule (pixel centres) and depth; a pixel whose centre lies
// within float rounding of a triangle edge may go to the other side. Auto: compute on CPU
// devices, graphics elsewhere.
enum class LabelRaster { Auto, Graphics, Compute };

struct LabelRendererConfig {
  Intrinsics intrinsics;
  float visibility_delta_m = 0.015f;  // BOP's delta: 15 mm
  // Count amodal pixels on a canvas of 3x the image (the image plus one image size on each
  // side), as bop_toolkit's calc_gt_info does for px_count_all and bbox_obj.
  bool enlarged_canvas = true;
  float near_m = 0.01f;
  // Frames recorded per submission (throughput on real GPUs); the full mode takes fewer when its
  // per-object buffers would exceed the device's texel-buffer limit (maxTexelBufferElements).
  uint32_t batch = 1;
  // Batches with their own readback memory (batch frames each): while the GPU renders into one,
  // the CPU reads the others (2 = double buffering). Allocated as the stream first needs them.
  uint32_t in_flight = 3;
  LabelMode mode = LabelMode::Full;
  // Labels + depth mode: frames drawn into one atlas render target per pass; 0 = as many as the
  // device's largest image holds (at most batch). Bounds the atlas's memory.
  uint32_t frames_per_pass = 0;
  LabelRaster raster = LabelRaster::Auto;
  // Host threads (at most one per frame of a batch; 0 = hardware threads) copying a batch's sensor
  // depth into its upload memory and, in render(), assembling its frames after readback: one
  // thread copying 1.2 MB a frame is slower than the GPU's whole full-mode frame (docs/benchmarks.md).
  uint32_t host_threads = 0;
  // Skip the back faces of meshes that are closed and wound outwards (mesh::isClosedAndOutward):
  // they are hidden behind front faces, so labels, depth and masks are the same for less
  // rasterising (docs/benchmarks.md). Open or inconsistently wound meshes (scans) are drawn two-sided.
  // Differs only where the camera is inside a closed mesh or the near plane cuts one (its inside
  // is then not drawn).
  bool cull_closed_meshes = true;
  // Full mode: read the rendered depth back (LabelFrame::depth, LabelView::depth). The exporters
  // need only labels, masks and statistics: without depth, a third less is copied from the GPU
  // per frame, and frames come with an empty depth image. The labels + depth mode always reads it.
  bool read_depth = true;
};

// One object to draw: a mesh added to the renderer, its pose and its ids.
struct RenderItem {
  uint32_t mesh = 0;
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  uint16_t class_id = 0;
  uint16_t instance_id = 0;
};

// One frame of a LabelBatch, read in place from the renderer's readback memory (no copy): the
// graphics path's id and depth arrays, or the compute rasteriser's 64-bit key per pixel (low
// word ~id, high word ~(float bits of 1 / depth): the nearest surface is the smallest key, and
// the all-ones clear value reads as background), decoded here.
class LabelView {
 public:
  LabelView() = default;
  LabelView(int width, int height, const uint32_t* ids, const float* depth)
      : width(width), height(height), ids_(ids), depth_(depth) {}
  LabelView(int width, int height, const uint64_t* keys) : width(width), height(height), keys_(keys) {}
  int width = 0, height = 0;
  // Pixel i, row-major: class_id | instance_id << 16 (0 = background).
  uint32_t id(size_t i) const { return keys_ ? ~uint32_t(keys_[i]) : ids_[i]; }
  // Whether depth(i) may be called: false in the full mode without LabelRendererConfig::read_depth.
  bool hasDepth() const { return keys_ || depth_; }
  // Rendered depth of the nearest object at pixel i, metres, 0 = none.
  float depth(size_t i) const {
    assert(hasDepth());
    if (!keys_) return depth_[i];
    const float inverse = std::bit_cast<float>(~uint32_t(keys_[i] >> 32));
    return inverse > 0.0f ? 1.0f / inverse : 0.0f;
  }
  static uint16_t classId(uint32_t id) { return uint16_t(id & 0xffffu); }
  static uint16_t instanceId(uint32_t id) { return uint16_t(id >> 16); }

 private:
  const uint32_t* ids_ = nullptr;
  const float* depth_ = nullptr;
  const uint64_t* keys_ = nullptr;
};

namespace detail {
struct LabelSlot;
// Frames per submission in the full mode: `batch`, fewer when `objects` per-object buffers of
// `texels_per_object` each (read as texels by the finish and canvas passes) would exceed
// `max_texels` (the device's maxTexelBufferElements); an error when one frame does.
uint32_t fullModeBatch(uint32_t batch, uint32_t objects, size_t texels_per_object, size_t max_texels);
}

// The frames of one submission, in the renderer's readback memory. Consumers share it through
// a shared_ptr; the renderer reuses the memory once the last copy is gone. It must not outlive
// the renderer.
class LabelBatch {
 public:
  explicit LabelBatch(const detail::LabelSlot& slot) : slot_(slot) {}
  size_t first() const;   // index of the batch's first frame among the render call's poses
  uint32_t size() const;  // frames
  LabelView view(uint32_t f) const;
  // Frame f as owned images with its objects (statistics; mask images when rendered with masks
  // and `mask_images`).
  LabelFrame frame(uint32_t f, bool mask_images = true) const;
  // Frame f's per-object masks as the GPU packed them, in place: per object (LabelFrame::objects
  // order) the amodal then the visible mask, each maskWordsPerRow() words per image row, bit u % 32
  // of a row's word u / 32 for pixel u. Null unless rendered with masks.
  const uint32_t* maskWords(uint32_t f) const;
  uint32_t maskWordsPerRow() const;

 private:
  const detail::LabelSlot& slot_;
};

class LabelRenderer {
 public:
  LabelRenderer(const gpu::Context& ctx, const LabelRendererConfig& config);
  ~LabelRenderer();
  LabelRenderer(const LabelRenderer&) = delete;
  LabelRenderer& operator=(const LabelRenderer&) = delete;

  // Uploads a mesh once; returns its id for RenderItem::mesh.
  uint32_t addMesh(const Mesh& mesh);
  const LabelRendererConfig& config() const { return config_; }

  // Renders frames with poses T_world_camera[i]; sensor_depth is empty or one image (metres) per
  // frame, same size as the intrinsics. `with_masks` also reads back per-object masks.
  std::vector<LabelFrame> render(const std::vector<Eigen::Isometry3d>& T_world_camera,
                                 const std::vector<RenderItem>& items,
                                 const std::vector<const ImageF32*>& sensor_depth = {}, bool with_masks = true);
  LabelFrame renderOne(const Eigen::Isometry3d& T_world_camera, const std::vector<RenderItem>& items,
                       const ImageF32* sensor_depth = nullptr, bool with_masks = true);

  // Renders what render() renders, batch by batch with up to config.in_flight batches submitted
  // ahead, and calls consume(batch) on this thread in frame order as each one completes: the
  // GPU renders the next batches while consumers read this one, and the CPU never waits for a
  // submission it could do without. Consumers may hand the batch to other threads (one encode
  // job per frame); a batch's memory is reused only after every copy of the pointer is gone, so
  // keeping in_flight batches beyond the call would stall the next one.
  using BatchConsumer = std::function<void(std::shared_ptr<const LabelBatch>)>;
  void renderStream(const std::vector<Eigen::Isometry3d>& T_world_camera, const std::vector<RenderItem>& items,
                    const std::vector<const ImageF32*>& sensor_depth, bool with_masks, const BatchConsumer& consume);

  // GPU time of the last render() or renderStream() call in milliseconds (timestamps; 0 if unsupported), in total
  // and per stage: copies of the batch's inputs from host memory (sensor depth, boxes), clears,
  // draws, finish pass (labels, masks, image statistics), canvas pass (px_count_all, bbox_obj),
  // copies of the results into host memory (the labels + depth mode's copies are in kDraw: one
  // per group of frames, between its passes).
  enum Stage { kUpload, kClear, kDraw, kFinish, kCanvas, kReadback, kStages };
  double lastGpuMs() const;
  const std::array<double, kStages>& lastGpuStagesMs() const { return last_gpu_stages_ms_; }

  // Where the calling thread spent the last renderStream() (or render()) call, wall-clock ms:
  // recording and submitting batches, waiting for the GPU to finish the oldest batch, waiting
  // for consumers to release a slot, and in consume() itself. Shows which side is the limit.
  struct StreamTimes {
    double record_ms = 0, gpu_wait_ms = 0, slot_wait_ms = 0, consume_ms = 0;
  };
  const StreamTimes& lastStreamTimes() const { return last_stream_times_; }

 private:
  struct Impl;
  const gpu::Context& ctx_;
  LabelRendererConfig config_;
  std::unique_ptr<Impl> impl_;
  std::array<double, kStages> last_gpu_stages_ms_{};
  StreamTimes last_stream_times_;
};

}  // namespace vklabel::render
