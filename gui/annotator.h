#pragma once
// The annotation workflow of vklabel-annotate, without a window: the scene, its cloud and object
// library, the views (map, mesh side view, label review) rendered offscreen, and every action a
// click or key triggers. Alignment is core/align's, the same calls `vklabel align` makes
// (tools/vklabel/cmd_align.cpp); results go to the scene's objects file atomically after every
// accepted change (align::addAlignedObject and friends), so a crash loses nothing.
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/align/cloud.h"
#include "core/align/model.h"
#include "core/align/refine.h"
#include "core/gpu/context.h"
#include "core/io/frame_source.h"
#include "core/mesh/object_library.h"
#include "core/render/label_renderer.h"
#include "core/scene/scene.h"
#include "gui/gizmo.h"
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

// A camera that orbits, pans and zooms about a pivot point in front of it.
struct OrbitCamera {
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  double pivot_m = 1.0;  // distance to the pivot along the viewing direction
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // yaw turns about this world axis

  void orbit(double yaw_rad, double pitch_rad);
  void pan(double right_m, double down_m);
  void zoom(double factor);  // pivot distance x factor
};

// The mesh side view's default camera: looking at the model's centroid from a fixed oblique
// direction, far enough to frame the whole model.
OrbitCamera meshViewCamera(const align::ModelCloud& model);

enum class Tool { None, Table, ThreeClick, OneClick };

struct AnnotatorOptions {
  align::SceneCloudOptions cloud;
  // Splat radius of clouds without per-point radii (a map.ply has them): surfels of a
  // merged-frame cloud (3 mm voxels) cover the surface.
  float splat_radius_m = 0.0025f;
  double nudge_m = 0.005;
  double nudge_deg = 5.0;
  // map.ply's confidence of stable surfels, marked by the confidence view (`vklabel fuse
  // --confidence`, ElasticFusion's 10).
  float stable_confidence = 10.0f;
};

class Annotator {
 public:
  Annotator(const gpu::Context& ctx, const std::string& scene_folder, const AnnotatorOptions& options = {});
  ~Annotator();

  // --- input (window coordinates) ---
  void resize(int width, int height);
  void click(double x, double y);            // left click: the active tool, or select a placed object
  // Left button: a press on the gizmo drags it (the object follows; one undoable move on
  // release); otherwise a press and release in about the same place is a click.
  void mouseDown(double x, double y);
  void mouseMove(double x, double y);
  void mouseUp(double x, double y);
  void drag(double dx, double dy, int button, double x, double y);  // 1 = orbit, 2 = pan (right, middle)
  void scroll(double x, double y, double steps);
  // Named keys (docs/gui.md): "T", "1", "3", "Enter", "R", "U", "Delete", "N", "I", "Left", ...
  void key(const std::string& name);

  // --- actions (what the keys and panel buttons call) ---
  void setTool(Tool tool);
  void chooseObject(const std::string& name);  // library entry for the next alignment
  void accept();
  void retry();
  void undo();
  // The gizmo, the nudge keys and ICP act on the proposal, else (no tool active) the selected
  // placed object, whose new pose is saved at once.
  void rerunIcp();
  void nudge(const Eigen::Vector3d& table_translation_m, double table_yaw_rad);
  void moveTarget(const Eigen::Isometry3d& motion);  // new pose = motion * pose (world)
  void selectInstance(int instance_id);
  void deleteSelected();
  void renameSelected();  // the selected instance becomes the chosen library object (pose kept)
  void save();
  void setReview(bool on);
  void setReviewFrame(int frame);
  void setColorMode(ColorMode mode);  // confidence only when the scene cloud has it
  void cycleColorMode();              // RGB -> normals -> confidence (when there) -> RGB
  void setMapCameraToFrame(int frame);  // a log frame's camera (needs the trajectory)

  // --- rendering ---
  void renderViews();  // map (+ mesh side view) or label review, at the current layout
  const Layout& layout() const { return layout_; }
  const ViewRenderer* mapView() const { return map_view_.get(); }
  const ViewRenderer* meshView() const { return layout_.mesh_visible ? mesh_view_.get() : nullptr; }
  const gpu::Image2D* reviewImage() const { return review_ ? review_image_.get() : nullptr; }
  ViewCamera mapCamera() const;
  ViewCamera meshCamera() const;
  // The map view's gizmo (map view pixels) on what moveTarget moves, at its centroid, along the
  // table frame's axes (the world's without a table frame); none when there is nothing to move.
  std::optional<Gizmo> gizmo();

  // --- state, for the panel and tests ---
  const scene::Scene& scene() const { return scene_; }
  const mesh::ObjectLibrary& library() const { return library_; }
  const std::vector<ObjectInstance>& objects() const { return objects_; }
  Tool tool() const { return tool_; }
  const std::string& chosenObject() const { return chosen_; }
  int selected() const { return selected_; }
  bool review() const { return review_; }
  int reviewFrame() const { return review_frame_; }
  int frameCount() const;
  size_t sceneClicks() const { return scene_clicks_.size(); }
  size_t modelClicks() const { return model_clicks_.size(); }
  struct Proposal {
    align::PoseFit fit;
    std::string method;
    std::string note;  // e.g. why 1-click is unsure
  };
  const std::optional<Proposal>& proposal() const { return proposal_; }
  const std::string& status() const { return status_; }
  ColorMode colorMode() const { return color_mode_; }
  bool hasConfidence() const { return !cloud_.confidences.empty(); }
  const AnnotatorOptions& options() const { return options_; }
  bool showHelp() const { return show_help_; }
  void toggleHelp() { show_help_ = !show_help_; }

 private:
  struct History {
    std::vector<ObjectInstance> objects;
    std::optional<Eigen::Isometry3d> T_world_table;
  };
  struct EditTarget {
    Eigen::Isometry3d T_world_object;
    std::string object;  // library name
  };
  std::optional<EditTarget> editTarget() const;
  Eigen::Matrix3d frameAxes() const;
  void replaceSelectedPose(const Eigen::Isometry3d& T_world_object, const std::optional<FitStats>& fit);
  void pushHistory();
  void restore(const History& h);
  void reloadObjects();
  void updateTarget();
  const align::ModelCloud& model(const std::string& name);
  uint32_t meshId(const std::string& mesh_path);
  void propose(const align::PoseFit& fit, const std::string& method, const std::string& note);
  void runThreeClick();
  void clickMap(const Pick& pick);
  ViewContent mapContent();
  ViewContent meshContent();
  void renderReview();
  void setStatus(const std::string& text);

  const gpu::Context& ctx_;
  AnnotatorOptions options_;
  scene::Scene scene_;
  mesh::ObjectLibrary library_;
  mesh::MeshCache meshes_;
  align::SceneCloud cloud_;
  align::AlignTarget target_;
  std::optional<Trajectory> trajectory_;
  std::vector<ObjectInstance> objects_;
  std::map<std::string, align::ModelCloud> models_;  // by library name
  std::map<std::string, uint32_t> mesh_ids_;         // by mesh path, in scene_gpu_
  std::unique_ptr<SceneGpu> scene_gpu_;
  uint32_t table_mesh_ = 0;
  std::unique_ptr<ViewRenderer> map_view_, mesh_view_;
  OrbitCamera map_camera_, mesh_camera_;
  std::string mesh_camera_for_;  // the model mesh_camera_ frames
  Layout layout_;
  int width_ = 1280, height_ = 800;

  Tool tool_ = Tool::None;
  std::string chosen_;
  std::vector<Eigen::Vector3d> scene_clicks_, model_clicks_;
  std::optional<Proposal> proposal_;
  int selected_ = 0;  // instance id, 0 = none
  std::vector<History> history_;
  std::vector<Eigen::Isometry3d> proposal_moves_;  // the proposal's poses before each move, for undo
  struct GizmoDrag {
    Gizmo gizmo;  // as at the press
    GizmoHandle handle;
    Eigen::Vector2d from;  // map view pixel of the press
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
  };
  std::optional<GizmoDrag> drag_;
  std::optional<Eigen::Vector2d> press_;  // window pixel of a left press off the gizmo
  ColorMode color_mode_ = ColorMode::Color;
  bool show_help_ = false;

  bool review_ = false;
  int review_frame_ = 0;
  std::unique_ptr<io::FrameSource> log_;
  std::unique_ptr<render::LabelRenderer> labels_;
  std::map<std::string, uint32_t> label_mesh_ids_;
  std::unique_ptr<gpu::Image2D> review_image_;
  std::string status_;
};

}  // namespace vklabel::gui
