#pragma once
// Headless label rasteriser (Vulkan graphics pipeline, no window, no colour attachments).
// For every frame and object it renders, in one pass, the object's amodal silhouette and
// nearest depth; a compute pass then derives the class/instance label images, the rendered
// depth, per-object visible masks (bop_toolkit's rule against the sensor depth, so unmodelled
// occluders such as a hand are not labelled) and per-object statistics in BOP's terms.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/gpu/buffer.h"
#include "core/gpu/context.h"
#include "core/types/image.h"
#include "core/types/intrinsics.h"
#include "core/types/mesh.h"

namespace vklabel::render {

// Full: everything below (BOP mode). LabelsDepth: only class/instance ids and the rendered depth
// of the nearest object, by a depth-tested draw into attachments (what pyrender's segmentation
// render gives); LabelFrame::objects stays empty and sensor depth is not used.
enum class LabelMode { Full, LabelsDepth };

struct LabelRendererConfig {
  Intrinsics intrinsics;
  float visibility_delta_m = 0.015f;  // BOP's delta: 15 mm
  // Count amodal pixels on a canvas of 3x the image (the image plus one image size on each
  // side), as bop_toolkit's calc_gt_info does for px_count_all and bbox_obj.
  bool enlarged_canvas = true;
  float near_m = 0.01f;
  uint32_t batch = 1;  // frames recorded per submission (throughput on real GPUs)
  LabelMode mode = LabelMode::Full;
  uint32_t unpack_threads = 0;  // threads assembling a batch's frames after readback; 0 = hardware threads
};

// One object to draw: a mesh added to the renderer, its pose and its ids.
struct RenderItem {
  uint32_t mesh = 0;
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  uint16_t class_id = 0;
  uint16_t instance_id = 0;
};

// Boxes are [x, y, width, height] in image pixels with width = max_x - min_x, as
// bop_toolkit's misc.calc_2d_bbox; [-1, -1, -1, -1] when empty. bbox_obj may extend beyond
// the image (it is measured on the enlarged canvas).
struct ObjectLabel {
  uint16_t class_id = 0;
  uint16_t instance_id = 0;
  Eigen::Isometry3d T_camera_object = Eigen::Isometry3d::Identity();
  uint32_t px_count_all = 0;    // amodal, on the enlarged canvas (== px_count_image without it)
  uint32_t px_count_image = 0;  // amodal, inside the image
  uint32_t px_count_valid = 0;  // amodal inside the image with valid sensor depth
  uint32_t px_count_visib = 0;  // visible
  double visib_fract = 0.0;     // px_count_visib / px_count_all (0 when px_count_all = 0)
  std::array<int, 4> bbox_obj{-1, -1, -1, -1};
  std::array<int, 4> bbox_visib{-1, -1, -1, -1};
  ImageGray8 mask;        // amodal silhouette inside the image, 0/1 (empty unless masks requested)
  ImageGray8 mask_visib;  // visible mask, 0/1
};

struct LabelFrame {
  ImageU16 class_ids;     // 0 = background
  ImageU16 instance_ids;  // 0 = background
  ImageF32 depth;         // rendered depth of the nearest object, metres, 0 = none
  std::vector<ObjectLabel> objects;  // in RenderItem order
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

  // GPU time of the last render() call in milliseconds (timestamps; 0 if unsupported), in total
  // and per stage: clears, draws, finish pass (labels, masks, image statistics), canvas pass
  // (px_count_all, bbox_obj).
  enum Stage { kClear, kDraw, kFinish, kCanvas };
  double lastGpuMs() const { return last_gpu_stages_ms_[0] + last_gpu_stages_ms_[1] + last_gpu_stages_ms_[2] + last_gpu_stages_ms_[3]; }
  const std::array<double, 4>& lastGpuStagesMs() const { return last_gpu_stages_ms_; }

 private:
  struct Impl;
  const gpu::Context& ctx_;
  LabelRendererConfig config_;
  std::unique_ptr<Impl> impl_;
  std::array<double, 4> last_gpu_stages_ms_{};
};

// Colour overlay of labels on the camera image (LabelFusion's _color_labels.png, here blended
// at 50 % over the RGB image so a person sees both). Colours come from a fixed palette by id.
ImageRgb8 colorLabels(const ImageU16& ids, const ImageRgb8* rgb = nullptr);
// The palette colour used for id (0 = black).
std::array<uint8_t, 3> labelColor(uint32_t id);

}  // namespace vklabel::render
