#include "gui/views.h"

#include <algorithm>
#include <cmath>

#include "core/export/label_colors.h"
#include "core/render/label_renderer.h"
#include "core/types/error.h"

namespace vklabel::gui {

Layout computeLayout(int width, int height, bool side_view) {
  Layout l;
  const int panel = std::min(kPanelWidth, width / 2);
  l.panel = {width - panel, 0, panel, height};
  const int left = width - panel;
  l.review = {0, 0, left, height};
  l.mesh_visible = side_view;
  if (side_view) {
    l.map = {0, 0, left / 2, height};
    l.mesh = {left / 2, 0, left - left / 2, height};
  } else {
    l.map = {0, 0, left, height};
  }
  return l;
}

namespace {

// A 1 m x 1 m square in the table frame's xy plane, to show the fitted plane.
Mesh tableSquare() {
  Mesh m;
  m.name = "table plane";
  m.positions = {{-0.5f, -0.5f, 0}, {0.5f, -0.5f, 0}, {0.5f, 0.5f, 0}, {-0.5f, 0.5f, 0}};
  m.normals.assign(4, Eigen::Vector3f::UnitZ());
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

Eigen::Vector4f objectColor(int instance_id, float alpha) {
  const auto c = exporters::labelColor(uint32_t(instance_id));
  return {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f, alpha};
}

}  // namespace

Views::Views(const gpu::Context& ctx, Document& document, const Tools& tools, LabelReview& review,
             StatusLine& status, const AnnotatorOptions& options)
    : ctx_(ctx),
      document_(document),
      tools_(tools),
      review_(review),
      status_(status),
      stable_confidence_(options.stable_confidence) {
  const align::SceneCloud& cloud = document_.cloud();
  scene_gpu_ = std::make_unique<SceneGpu>(ctx_);
  std::vector<gui::layout::ViewSurfel> surfels(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i)
    surfels[i] = makeSurfel(cloud.positions[i], cloud.normals[i],
                            cloud.colors.empty() ? Eigen::Vector3f(0.7f, 0.7f, 0.7f) : cloud.colors[i],
                            cloud.radii.empty() ? options.splat_radius_m : cloud.radii[i],
                            document_.hasConfidence() ? cloud.confidences[i] : 0.0f);
  scene_gpu_->setSurfels(surfels);
  table_mesh_ = scene_gpu_->addMesh(tableSquare());

  // Start where the log starts, looking at the scene; else from above the cloud's centre.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : cloud.positions) centre += p.cast<double>();
  centre /= double(std::max<size_t>(1, cloud.size()));
  const auto& T_world_table = document_.scene().T_world_table;
  map_camera_.up = T_world_table ? Eigen::Vector3d(T_world_table->linear().col(2)) : Eigen::Vector3d::UnitZ();
  if (document_.frameCount() > 0) {
    setMapCameraToFrame(0);
  } else {
    map_camera_.pivot_m = 1.5;
    map_camera_.T_world_camera = lookAt(centre + Eigen::Vector3d(0, -1.0, 1.1), centre, map_camera_.up);
  }
  relayout();
}

Views::~Views() = default;

void Views::resize(int width, int height) {
  width_ = width, height_ = height;
  relayout();
}

void Views::toolChanged() {
  const std::string& chosen = tools_.chosenObject();
  if (tools_.tool() == Tool::ThreeClick && !chosen.empty() && mesh_camera_for_ != chosen) {
    mesh_camera_ = meshViewCamera(document_.model(chosen));
    mesh_camera_for_ = chosen;
  }
  relayout();
}

void Views::relayout() {
  const bool side = tools_.tool() == Tool::ThreeClick && !tools_.chosenObject().empty() && !reviewing_;
  layout_ = computeLayout(width_, height_, side);
  const auto fit = [&](std::unique_ptr<ViewRenderer>& v, const Rect& r) {
    if (r.width <= 0 || r.height <= 0) return;
    if (!v || int(v->width()) != r.width || int(v->height()) != r.height)
      v = std::make_unique<ViewRenderer>(ctx_, uint32_t(r.width), uint32_t(r.height));
  };
  fit(map_view_, layout_.map);
  if (side) fit(mesh_view_, layout_.mesh);
}

ViewCamera Views::mapCamera() const {
  return {viewIntrinsics(layout_.map.width, layout_.map.height), map_camera_.T_world_camera};
}

ViewCamera Views::meshCamera() const {
  return {viewIntrinsics(layout_.mesh.width, layout_.mesh.height), mesh_camera_.T_world_camera};
}

void Views::setMapCameraToFrame(int frame) {
  const std::optional<Trajectory>& trajectory = document_.trajectory();
  VKL_CHECK(trajectory) << document_.scene().folder << ": no trajectory, so no camera of frame " << frame;
  VKL_CHECK(frame >= 0 && size_t(frame) < trajectory->size())
      << "frame " << frame << " outside the trajectory's 0.." << trajectory->size() - 1;
  map_camera_.T_world_camera = trajectory->poses[size_t(frame)].T_world_camera;
  map_camera_.pivot_m = 0.8;
}

void Views::drag(double dx, double dy, int button, double x, double y) {
  const bool mesh = layout_.mesh_visible && layout_.mesh.contains(x, y);
  if (!mesh && !layout_.map.contains(x, y)) return;
  OrbitCamera& c = mesh ? mesh_camera_ : map_camera_;
  const double f = viewIntrinsics(1, mesh ? layout_.mesh.height : layout_.map.height).fy;
  if (button == 1) c.orbit(-dx * 0.01, -dy * 0.01);
  if (button == 2) c.pan(-dx * c.pivot_m / f, -dy * c.pivot_m / f);
}

void Views::scroll(double x, double y, double steps) {
  const bool mesh = layout_.mesh_visible && layout_.mesh.contains(x, y);
  (mesh ? mesh_camera_ : map_camera_).zoom(std::pow(0.85, steps));
}

void Views::setReview(bool on) {
  if (on && !document_.trajectory()) return status_.set("label review needs the scene's trajectory");
  reviewing_ = on;
  relayout();
  if (on) review_.setFrame(review_.frame());
}

void Views::setColorMode(ColorMode mode) {
  if (mode == ColorMode::Confidence && !document_.hasConfidence())
    return status_.set("the scene cloud has no confidence (map.ply from vklabel fuse has it)");
  color_mode_ = mode;
  status_.set(std::string("map colours: ") + colorModeName(mode));
}

void Views::cycleColorMode() {
  switch (color_mode_) {
    case ColorMode::Color:
      return setColorMode(ColorMode::Normals);
    case ColorMode::Normals:
      return setColorMode(document_.hasConfidence() ? ColorMode::Confidence : ColorMode::Color);
    case ColorMode::Confidence:
      return setColorMode(ColorMode::Color);
  }
}

void Views::setSceneMeshShown(bool on) {
  if (on && !document_.sceneMesh())
    return status_.set("the scene has no mesh (scene.yaml 'mesh', written by vklabel mesh)");
  if (on && !scene_mesh_) scene_mesh_ = scene_gpu_->addMesh(*document_.sceneMesh());
  scene_mesh_shown_ = on;
  status_.set(on ? "showing the scene mesh" : "showing the map");
}

uint32_t Views::meshId(const std::string& object_name) {
  auto it = mesh_ids_.find(object_name);
  if (it != mesh_ids_.end()) return it->second;
  const uint32_t id = scene_gpu_->addMesh(*document_.mesh(object_name));
  mesh_ids_[object_name] = id;
  return id;
}

ViewContent Views::mapContent() {
  ViewContent c;
  c.mode = color_mode_;
  c.stable_confidence = stable_confidence_;
  const std::optional<Proposal>& proposal = tools_.proposal();
  const std::optional<GizmoDrag>& drag = tools_.gizmoDrag();
  // While the gizmo is dragged, what it moves is drawn where it would go.
  const Eigen::Isometry3d motion = drag ? drag->motion : Eigen::Isometry3d::Identity();
  // Placed objects first: their draw index is their pick index (Tools::clickMap).
  for (const auto& o : document_.objects()) {
    const bool selected = o.instance_id == tools_.selected();
    const Eigen::Isometry3d moving = selected && !proposal ? motion : Eigen::Isometry3d::Identity();
    c.meshes.push_back({meshId(o.object), moving * o.T_world_object,
                        objectColor(o.instance_id, selected ? 0.5f : 1.0f)});
  }
  if (scene_mesh_shown_) {
    c.show_map = false;
    c.meshes.push_back({*scene_mesh_, Eigen::Isometry3d::Identity(), {0.72f, 0.72f, 0.68f, 1.0f}});
  }
  const auto& T_world_table = document_.scene().T_world_table;
  if (T_world_table && tools_.tool() == Tool::Table)
    c.meshes.push_back({table_mesh_, *T_world_table, {0.2f, 0.6f, 1.0f, 0.35f}});
  if (proposal)
    c.meshes.push_back({meshId(tools_.chosenObject()),
                        motion * proposal->fit.T_world_object,
                        proposal->fit.quality.passed ? Eigen::Vector4f(0.2f, 1.0f, 0.3f, 0.55f)
                                                     : Eigen::Vector4f(1.0f, 0.4f, 0.2f, 0.55f)});
  c.markers.push_back({tools_.sceneClicks(), {1.0f, 0.9f, 0.1f}, 6.0f});
  if (const std::optional<Gizmo> g = tools_.gizmo(mapCamera()))
    c.lines = gizmoLines(*g, drag ? std::optional<GizmoHandle>(drag->handle) : std::nullopt);
  return c;
}

ViewContent Views::meshContent() {
  ViewContent c;
  c.show_map = false;
  c.meshes.push_back({meshId(tools_.chosenObject()), Eigen::Isometry3d::Identity(),
                      {0.75f, 0.75f, 0.7f, 1.0f}});
  c.markers.push_back({tools_.modelClicks(), {1.0f, 0.9f, 0.1f}, 6.0f});
  return c;
}

void Views::render() {
  if (reviewing_) return review_.render();
  if (map_view_) map_view_->render(*scene_gpu_, mapCamera(), mapContent());
  if (layout_.mesh_visible && mesh_view_) mesh_view_->render(*scene_gpu_, meshCamera(), meshContent());
}

}  // namespace vklabel::gui
