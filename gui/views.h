#pragma once
// What the left of the window shows: the map view (the scene cloud as splats, the placed objects,
// the proposal, the clicked points and the gizmo) and, while 3 points are clicked, the mesh side
// view (the chosen library mesh and its clicked points), each an offscreen ViewRenderer seen by its
// own orbit camera; or, in review, the LabelReview's image instead. Where each view is in the
// window (the Layout) follows the Tools' state; clicks are read from the pick targets rendered here.
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "core/gpu/context.h"
#include "core/gpu/image.h"
#include "gui/annotator_options.h"
#include "gui/document.h"
#include "gui/label_review.h"
#include "gui/orbit_camera.h"
#include "gui/status_line.h"
#include "gui/tools.h"
#include "gui/view_renderer.h"

namespace vklabel::gui {

// Pixel rectangle of the window.
struct Rect {
  int x = 0, y = 0, width = 0, height = 0;
  bool contains(double px, double py) const { return px >= x && py >= y && px < x + width && py < y + height; }
};

// Where things are in a window of width x height: the side panel on the right, the map view
// left of it, split with the mesh side view while clicking 3 points.
struct Layout {
  Rect map, mesh, review, panel;
  bool mesh_visible = false;
};
constexpr int kPanelWidth = 380;
Layout computeLayout(int width, int height, bool side_view);

class Views {
 public:
  Views(const gpu::Context& ctx, Document& document, const Tools& tools, LabelReview& review, StatusLine& status,
        const AnnotatorOptions& options);
  ~Views();

  void resize(int width, int height);  // of the window
  // After the tool changed: the mesh side view frames the chosen object, the layout follows.
  void toolChanged();
  const Layout& layout() const { return layout_; }

  // --- cameras ---
  ViewCamera mapCamera() const;
  ViewCamera meshCamera() const;
  void setMapCameraToFrame(int frame);                            // a log frame's camera (needs the trajectory)
  void setMapUp(const Eigen::Vector3d& up) { map_camera_.up = up; }  // the map camera's yaw axis
  // Right (1, orbit) or middle (2, pan) button drag by (dx, dy) pixels, at (x, y) in the window.
  void drag(double dx, double dy, int button, double x, double y);
  void scroll(double x, double y, double steps);  // zoom, in the view under (x, y)

  // --- what they show ---
  bool reviewing() const { return reviewing_; }
  void setReview(bool on);  // needs the trajectory
  ColorMode colorMode() const { return color_mode_; }
  void setColorMode(ColorMode mode);  // confidence only when the scene cloud has it
  void cycleColorMode();              // RGB -> normals -> confidence (when there) -> RGB
  // The scene mesh (shaded, pickable like the map) instead of the map's splats; only when the
  // document has one.
  bool sceneMeshShown() const { return scene_mesh_shown_; }
  void setSceneMeshShown(bool on);

  void render();  // map (+ mesh side view) or label review, at the current layout
  const ViewRenderer* mapView() const { return map_view_.get(); }
  const ViewRenderer* meshView() const { return layout_.mesh_visible ? mesh_view_.get() : nullptr; }
  const gpu::Image2D* reviewImage() const { return reviewing_ ? review_.image() : nullptr; }

 private:
  void relayout();
  uint32_t meshId(const std::string& object_name);
  ViewContent mapContent();
  ViewContent meshContent();

  const gpu::Context& ctx_;
  Document& document_;
  const Tools& tools_;
  LabelReview& review_;
  StatusLine& status_;
  float stable_confidence_;
  std::unique_ptr<SceneGpu> scene_gpu_;
  std::map<std::string, uint32_t> mesh_ids_;  // by object name, in scene_gpu_
  uint32_t table_mesh_ = 0;
  std::optional<uint32_t> scene_mesh_;  // in scene_gpu_, uploaded when first shown
  bool scene_mesh_shown_ = false;
  std::unique_ptr<ViewRenderer> map_view_, mesh_view_;
  OrbitCamera map_camera_, mesh_camera_;
  std::string mesh_camera_for_;  // the model mesh_camera_ frames
  Layout layout_;
  int width_ = 1280, height_ = 800;
  bool reviewing_ = false;
  ColorMode color_mode_ = ColorMode::Color;
};

}  // namespace vklabel::gui
