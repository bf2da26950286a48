#pragma once
// The annotation GUI's offscreen view renderer (no window): the surfel map as splats (colour,
// normals or confidence), meshes in place (semi-transparent ones for a selection or a proposal),
// clicked points as markers, line segments (the gizmo), and a pick target holding the 3-D point
// and what was hit under every pixel, read back for clicks. The window only shows the colour
// image; tests render headless.
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/gpu/buffer.h"
#include "core/gpu/context.h"
#include "core/gpu/graphics.h"
#include "core/gpu/pipeline.h"
#include "core/render/draw_items.h"
#include "core/gpu/timing.h"
#include "core/types/image.h"
#include "core/types/intrinsics.h"
#include "core/types/mesh.h"
#include "gui/layout.h"

namespace vklabel::gui {

// A pinhole view camera (docs/conventions.md: pixel centres at integers, z forward, y down).
struct ViewCamera {
  Intrinsics K;  // width x height = the view's size in pixels
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  double near_m = 0.02, far_m = 30.0;

  // Pixel of a world point; false when it is behind the camera.
  bool project(const Eigen::Vector3d& world, Eigen::Vector2d* pixel) const;
};

// Square pixels with a vertical field of view, principal point in the centre.
Intrinsics viewIntrinsics(int width, int height, double vertical_fov_deg = 50.0);

enum class ColorMode { Color = VKL_VIEW_COLOR, Normals = VKL_VIEW_NORMALS, Confidence = VKL_VIEW_CONFIDENCE };
// "rgb", "normals", "confidence" (the replay's `colors` event and the panel).
const char* colorModeName(ColorMode mode);
std::optional<ColorMode> colorModeByName(const std::string& name);

// The confidence ramp of view_resolve.frag (gui/layout.h), for the panel's legend and tests.
Eigen::Vector3f confidenceColor(float confidence, float stable_confidence);

// The map and the meshes, on the GPU, shared by every view.
class SceneGpu {
 public:
  explicit SceneGpu(const gpu::Context& ctx) : ctx_(ctx) {}
  void setSurfels(const std::vector<gui::layout::ViewSurfel>& surfels);
  size_t surfelCount() const { return surfel_count_; }
  uint32_t addMesh(const Mesh& mesh);  // returns its id for MeshDraw::mesh

 private:
  friend class ViewRenderer;
  struct GpuMesh {
    render::detail::MeshBuffers buffers;  // vertices: position, normal (6 floats)
  };
  const gpu::Context& ctx_;
  gpu::Buffer<gui::layout::ViewSurfel> surfels_;
  size_t surfel_count_ = 0;
  std::vector<GpuMesh> meshes_;
};

// One surfel for the view: colour RGB in [0, 1].
gui::layout::ViewSurfel makeSurfel(const Eigen::Vector3f& position, const Eigen::Vector3f& normal,
                                   const Eigen::Vector3f& rgb, float radius_m, float confidence = 0.0f);

struct MeshDraw {
  uint32_t mesh = 0;
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  Eigen::Vector4f rgba{0.7f, 0.7f, 0.7f, 1.0f};  // alpha < 1: drawn after the opaque ones, not pickable
};

struct Markers {
  std::vector<Eigen::Vector3d> points;  // world
  Eigen::Vector3f rgb{1.0f, 0.9f, 0.1f};
  float radius_px = 6.0f;
};

// World line segments drawn on top, width_px wide on screen, colour only (not in the pick
// target): the gizmo.
struct Lines {
  std::vector<Eigen::Vector3d> points;  // world, two per segment
  Eigen::Vector3f rgb{1.0f, 1.0f, 1.0f};
  float width_px = 3.0f;
};

// Splats are at most this many pixels in radius (a surfel seen from very near leaves gaps).
constexpr float kMaxSplatRadiusPx = 6.0f;

struct ViewContent {
  bool show_map = true;
  ColorMode mode = ColorMode::Color;
  float stable_confidence = 10.0f;  // ColorMode::Confidence: where the ramp marks stable surfels
  std::vector<MeshDraw> meshes;
  std::vector<Markers> markers;
  std::vector<Lines> lines;  // under the markers
  Eigen::Vector3f background{0.12f, 0.12f, 0.14f};
};

// What a click hit: the 3-D point (world) and whether it is the map or which mesh draw.
struct Pick {
  bool hit = false;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  int mesh = -1;  // index into ViewContent::meshes; -1 = the map
};

class ViewRenderer {
 public:
  ViewRenderer(const gpu::Context& ctx, uint32_t width, uint32_t height);
  ~ViewRenderer();
  uint32_t width() const { return target_.width(); }
  uint32_t height() const { return target_.height(); }

  // Renders and waits; the camera's intrinsics must match the view's size.
  void render(const SceneGpu& scene, const ViewCamera& camera, const ViewContent& content);
  const gpu::Image2D& colorImage() const { return target_.color(0); }  // RGBA8
  ImageRgb8 readColor() const;
  // Reads back the pick target at pixel (u, v) of the last render.
  Pick pick(int u, int v) const;
  // GPU time of the last render's stages (zeros where the queue has no timestamps), for --bench.
  struct StageTimes {
    double splat_ms = 0;    // clearing and splatting the map (compute)
    double resolve_ms = 0;  // shading the splats (full-view fragment pass)
    double draw_ms = 0;     // meshes and markers
  };
  const StageTimes& stageTimes() const { return stage_times_; }

 private:
  const gpu::Context& ctx_;
  gpu::RenderTarget target_;
  gpu::ComputePipeline splat_;
  gpu::GraphicsPipeline resolve_, meshes_, transparent_, markers_, lines_;
  gpu::Buffer<gui::layout::ViewParams> params_;
  gpu::Buffer<uint64_t> nearest_;  // per pixel: depth bits << 32 | surfel index (view_splat.comp)
  gpu::Buffer<float> points_;      // line and marker points of the last render; grown, not reallocated per frame
  size_t mesh_draws_ = 0;
  gpu::GpuTimer timer_;
  StageTimes stage_times_;
};

}  // namespace vklabel::gui
