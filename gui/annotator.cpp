#include "gui/annotator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/align/one_click.h"
#include "core/align/scene_objects.h"
#include "core/align/table.h"
#include "core/export/label_colors.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/mesh_io.h"
#include "core/types/error.h"

namespace vklabel::gui {

namespace fs = std::filesystem;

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

void OrbitCamera::orbit(double yaw_rad, double pitch_rad) {
  const Eigen::Vector3d pivot = T_world_camera * Eigen::Vector3d(0, 0, pivot_m);
  const Eigen::Vector3d right = T_world_camera.linear().col(0);
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(yaw_rad, up) * Eigen::AngleAxisd(pitch_rad, right)).toRotationMatrix();
  T_world_camera.linear() = R * T_world_camera.linear();
  T_world_camera.translation() = pivot + R * (T_world_camera.translation() - pivot);
}

void OrbitCamera::pan(double right_m, double down_m) {
  T_world_camera.translation() += T_world_camera.linear() * Eigen::Vector3d(right_m, down_m, 0);
}

void OrbitCamera::zoom(double factor) {
  const Eigen::Vector3d pivot = T_world_camera * Eigen::Vector3d(0, 0, pivot_m);
  pivot_m = std::clamp(pivot_m * factor, 0.02, 50.0);
  T_world_camera.translation() = pivot - T_world_camera.linear().col(2) * pivot_m;
}

namespace {

// Camera at `eye` looking at `at`, image y pointing along -up as far as possible.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& at, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (at - eye).normalized();
  Eigen::Vector3d x = z.cross(-up);
  if (x.norm() < 1e-6) x = z.unitOrthogonal();
  x.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, z.cross(x), z;
  T.translation() = eye;
  return T;
}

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

OrbitCamera meshViewCamera(const align::ModelCloud& model) {
  OrbitCamera c;
  c.up = Eigen::Vector3d::UnitZ();
  // 50 degrees vertical field of view: 2.6 radii frame the model with a margin.
  c.pivot_m = std::max(0.05, 2.6 * model.radius);
  const Eigen::Vector3d dir = Eigen::Vector3d(0.8, -1.0, 0.7).normalized();
  c.T_world_camera = lookAt(model.centroid + dir * c.pivot_m, model.centroid, c.up);
  return c;
}

Annotator::Annotator(const gpu::Context& ctx, const std::string& scene_folder, const AnnotatorOptions& options)
    : ctx_(ctx), options_(options), scene_(scene::loadScene(scene_folder)) {
  VKL_CHECK(!scene_.files.library.empty())
      << scene_.folder << "/scene.yaml: no 'library' (object_data.yaml) to take meshes and class ids from";
  library_ = mesh::ObjectLibrary::load(scene_.path(scene_.files.library));
  std::string source;
  cloud_ = align::loadSceneCloud(scene_, options_.cloud, &source);
  std::fprintf(stderr, "vklabel-annotate: scene cloud from %s\n", source.c_str());
  const std::string traj = scene_.path(scene_.files.trajectory);
  if (fs::exists(traj)) trajectory_ = io::readTrajectory(traj);
  reloadObjects();
  updateTarget();

  scene_gpu_ = std::make_unique<SceneGpu>(ctx_);
  std::vector<gui::layout::ViewSurfel> surfels(cloud_.size());
  for (size_t i = 0; i < cloud_.size(); ++i)
    surfels[i] = makeSurfel(cloud_.positions[i], cloud_.normals[i],
                            cloud_.colors.empty() ? Eigen::Vector3f(0.7f, 0.7f, 0.7f) : cloud_.colors[i],
                            cloud_.radii.empty() ? options_.splat_radius_m : cloud_.radii[i],
                            hasConfidence() ? cloud_.confidences[i] : 0.0f);
  scene_gpu_->setSurfels(surfels);
  table_mesh_ = scene_gpu_->addMesh(tableSquare());
  if (!library_.empty()) chosen_ = library_.objects().front().name;

  // Start where the log starts, looking at the scene; else from above the cloud's centre.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : cloud_.positions) centre += p.cast<double>();
  centre /= double(std::max<size_t>(1, cloud_.size()));
  map_camera_.up = scene_.T_world_table ? Eigen::Vector3d(scene_.T_world_table->linear().col(2)) : Eigen::Vector3d::UnitZ();
  if (trajectory_ && !trajectory_->empty()) {
    setMapCameraToFrame(0);
  } else {
    map_camera_.pivot_m = 1.5;
    map_camera_.T_world_camera = lookAt(centre + Eigen::Vector3d(0, -1.0, 1.1), centre, map_camera_.up);
  }
  resize(width_, height_);
  setStatus("scene " + scene_.folder + ": " + std::to_string(cloud_.size()) + " points, " +
            std::to_string(objects_.size()) + " objects; press H for help");
}

Annotator::~Annotator() = default;

void Annotator::setStatus(const std::string& text) {
  status_ = text;
  std::fprintf(stderr, "vklabel-annotate: %s\n", text.c_str());
}

void Annotator::reloadObjects() {
  const std::string path = scene_.path(scene_.files.objects);
  objects_ = fs::exists(path) ? scene::loadObjects(path) : std::vector<ObjectInstance>{};
}

void Annotator::updateTarget() { target_ = align::makeTarget(cloud_, scene_.T_world_table); }

const align::ModelCloud& Annotator::model(const std::string& name) {
  auto it = models_.find(name);
  if (it != models_.end()) return it->second;
  std::vector<std::string> warnings;
  const auto mesh = meshes_.get(library_.get(name), &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "vklabel-annotate: warning: %s\n", w.c_str());
  return models_.emplace(name, align::makeModelCloud(*mesh)).first->second;
}

uint32_t Annotator::meshId(const std::string& mesh_path) {
  auto it = mesh_ids_.find(mesh_path);
  if (it != mesh_ids_.end()) return it->second;
  const uint32_t id = scene_gpu_->addMesh(*meshes_.get(mesh_path));
  mesh_ids_[mesh_path] = id;
  return id;
}

int Annotator::frameCount() const { return trajectory_ ? int(trajectory_->size()) : 0; }

void Annotator::resize(int width, int height) {
  width_ = width, height_ = height;
  const bool side = tool_ == Tool::ThreeClick && !chosen_.empty() && !review_;
  layout_ = computeLayout(width, height, side);
  const auto fit = [&](std::unique_ptr<ViewRenderer>& v, const Rect& r) {
    if (r.width <= 0 || r.height <= 0) return;
    if (!v || int(v->width()) != r.width || int(v->height()) != r.height)
      v = std::make_unique<ViewRenderer>(ctx_, uint32_t(r.width), uint32_t(r.height));
  };
  fit(map_view_, layout_.map);
  if (side) fit(mesh_view_, layout_.mesh);
}

ViewCamera Annotator::mapCamera() const {
  return {viewIntrinsics(layout_.map.width, layout_.map.height), map_camera_.T_world_camera};
}

ViewCamera Annotator::meshCamera() const {
  return {viewIntrinsics(layout_.mesh.width, layout_.mesh.height), mesh_camera_.T_world_camera};
}

void Annotator::setMapCameraToFrame(int frame) {
  VKL_CHECK(trajectory_) << scene_.folder << ": no trajectory, so no camera of frame " << frame;
  VKL_CHECK(frame >= 0 && size_t(frame) < trajectory_->size())
      << "frame " << frame << " outside the trajectory's 0.." << trajectory_->size() - 1;
  map_camera_.T_world_camera = trajectory_->poses[size_t(frame)].T_world_camera;
  map_camera_.pivot_m = 0.8;
}

void Annotator::setTool(Tool tool) {
  tool_ = tool;
  scene_clicks_.clear();
  model_clicks_.clear();
  proposal_.reset();
  proposal_moves_.clear();
  drag_.reset();
  if (tool == Tool::ThreeClick && !chosen_.empty() && mesh_camera_for_ != chosen_) {
    mesh_camera_ = meshViewCamera(model(chosen_));
    mesh_camera_for_ = chosen_;
  }
  resize(width_, height_);
  static const char* kHints[] = {"", "click a table point in the map", "click 3 points on the object, then the same 3 on the mesh",
                                 "click the object once in the map"};
  if (tool != Tool::None) setStatus(std::string(kHints[int(tool)]) + (tool == Tool::Table ? "" : " (" + chosen_ + ")"));
}

void Annotator::chooseObject(const std::string& name) {
  library_.get(name);  // throws naming the known objects
  chosen_ = name;
  if (tool_ == Tool::ThreeClick || tool_ == Tool::OneClick) setTool(tool_);
  setStatus("object " + name);
}

void Annotator::click(double x, double y) {
  if (review_) return;
  if (layout_.map.contains(x, y) && map_view_) {
    clickMap(map_view_->pick(int(x) - layout_.map.x, int(y) - layout_.map.y));
  } else if (layout_.mesh_visible && layout_.mesh.contains(x, y) && mesh_view_) {
    const Pick p = mesh_view_->pick(int(x) - layout_.mesh.x, int(y) - layout_.mesh.y);
    if (!p.hit) return setStatus("no mesh surface under the click");
    if (model_clicks_.size() >= 3) return setStatus("3 mesh points already; R to start again");
    model_clicks_.push_back(p.point);
    runThreeClick();
  }
}

void Annotator::mouseDown(double x, double y) {
  press_.reset();
  if (!review_ && layout_.map.contains(x, y))
    if (const std::optional<Gizmo> g = gizmo()) {
      const Eigen::Vector2d px(x - layout_.map.x, y - layout_.map.y);
      if (const auto handle = hitGizmo(*g, mapCamera(), px)) {
        drag_ = GizmoDrag{*g, *handle, px};
        return;
      }
    }
  press_ = Eigen::Vector2d(x, y);
}

void Annotator::mouseMove(double x, double y) {
  if (drag_)
    drag_->motion = dragGizmo(drag_->gizmo, mapCamera(), drag_->handle, drag_->from,
                              Eigen::Vector2d(x - layout_.map.x, y - layout_.map.y));
}

void Annotator::mouseUp(double x, double y) {
  if (drag_) {
    mouseMove(x, y);
    const Eigen::Isometry3d motion = drag_->motion;
    drag_.reset();
    if (!motion.isApprox(Eigen::Isometry3d::Identity())) moveTarget(motion);
    return;
  }
  if (press_ && (Eigen::Vector2d(x, y) - *press_).norm() < 4) click(x, y);
  press_.reset();
}

void Annotator::clickMap(const Pick& pick) {
  if (!pick.hit) return setStatus("nothing under the click");
  try {
    if (tool_ == Tool::Table) {
      const align::TablePlane t = align::fitTablePlane(cloud_, pick.point);
      pushHistory();
      align::saveTableFrame(scene_, t.T_world_table);
      scene_.T_world_table = t.T_world_table;
      map_camera_.up = t.normal;
      updateTarget();
      tool_ = Tool::None;
      char buf[160];
      std::snprintf(buf, sizeof(buf), "table: %zu of %zu points within 2 cm, RMS %.2f mm (saved)", t.inliers,
                    t.region, t.rms_m * 1000);
      return setStatus(buf);
    }
    if (tool_ == Tool::OneClick) {
      const align::OneClickResult r = align::alignOneClick(target_, model(chosen_), pick.point);
      propose(r.best, "1-click", r.sure ? "" : "unsure: " + r.reason + " (accept anyway, nudge, or use 3 clicks)");
      return;
    }
    if (tool_ == Tool::ThreeClick) {
      if (scene_clicks_.size() >= 3) return setStatus("3 scene points already; click the mesh, or R");
      scene_clicks_.push_back(pick.point);
      return runThreeClick();
    }
  } catch (const Error& e) {
    return setStatus(std::string("failed: ") + e.what());
  }
  // No tool: a click on a placed object selects it.
  if (pick.mesh >= 0) {
    int k = 0;
    for (const auto& o : objects_)
      if (k++ == pick.mesh) return selectInstance(o.instance_id);
  }
  selected_ = 0;
}

void Annotator::runThreeClick() {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%zu of 3 scene points, %zu of 3 mesh points", scene_clicks_.size(),
                model_clicks_.size());
  if (scene_clicks_.size() < 3 || model_clicks_.size() < 3) return setStatus(buf);
  try {
    double landmark_rms = 0;
    const align::PoseFit fit =
        align::alignThreePoint(target_, model(chosen_), scene_clicks_, model_clicks_, {}, &landmark_rms);
    std::snprintf(buf, sizeof(buf), "landmark residual %.1f mm", landmark_rms * 1000);
    propose(fit, "3-point", buf);
  } catch (const Error& e) {
    setStatus(std::string("failed: ") + e.what() + " (U removes the last click, R starts again)");
  }
}

void Annotator::propose(const align::PoseFit& fit, const std::string& method, const std::string& note) {
  proposal_ = Proposal{fit, method, note};
  proposal_moves_.clear();
  char buf[200];
  std::snprintf(buf, sizeof(buf), "%s: RMSE %.2f mm, inliers %.1f %%, overlap %.1f %% -> %s. Enter accepts, R retries",
                method.c_str(), fit.quality.rmse_m * 1000, 100 * fit.quality.inlier_fraction,
                100 * fit.quality.overlap, fit.quality.passed ? "pass" : "FAIL");
  setStatus(std::string(buf) + (note.empty() ? "" : "; " + note));
}

void Annotator::accept() {
  if (!proposal_) return setStatus("nothing to accept");
  pushHistory();
  const ObjectInstance p =
      align::addAlignedObject(scene_, library_.get(chosen_), proposal_->fit.T_world_object, proposal_->fit.quality,
                              proposal_->method);
  reloadObjects();
  selected_ = p.instance_id;
  setTool(Tool::None);
  setStatus("accepted instance " + std::to_string(p.instance_id) + " (" + p.object +
            "), saved to " + scene_.files.objects);
}

void Annotator::retry() {
  const Tool t = tool_;
  setTool(t);
  setStatus("cleared; click again");
}

void Annotator::pushHistory() { history_.push_back({objects_, scene_.T_world_table}); }

void Annotator::restore(const History& h) {
  scene::saveObjects(scene_.path(scene_.files.objects), h.objects);
  const bool same_table = h.T_world_table.has_value() == scene_.T_world_table.has_value() &&
                          (!h.T_world_table || h.T_world_table->isApprox(*scene_.T_world_table));
  if (!same_table) {
    scene::Scene s = scene::loadScene(scene_.folder);
    s.T_world_table = h.T_world_table;
    scene::saveScene(s);
    scene_.T_world_table = h.T_world_table;
    updateTarget();
  }
  reloadObjects();
}

void Annotator::undo() {
  // Pending clicks go first, one at a time; then the proposal; then saved changes.
  if (!model_clicks_.empty() && !proposal_) {
    model_clicks_.pop_back();
    return setStatus("removed the last mesh point");
  }
  if (!scene_clicks_.empty() && !proposal_) {
    scene_clicks_.pop_back();
    return setStatus("removed the last scene point");
  }
  if (proposal_ && !proposal_moves_.empty()) {
    proposal_->fit.T_world_object = proposal_moves_.back();
    proposal_moves_.pop_back();
    return setStatus("undid the last move of the proposal");
  }
  if (proposal_) {
    proposal_.reset();
    if (!model_clicks_.empty()) model_clicks_.pop_back();
    return setStatus("proposal discarded");
  }
  if (history_.empty()) return setStatus("nothing to undo");
  restore(history_.back());
  history_.pop_back();
  // The selection stays when the undone step kept its object (a move, a rename).
  const auto kept = [&](const ObjectInstance& o) { return o.instance_id == selected_; };
  if (std::none_of(objects_.begin(), objects_.end(), kept)) selected_ = 0;
  setStatus("undone (saved)");
}

std::optional<Annotator::EditTarget> Annotator::editTarget() const {
  if (proposal_) return EditTarget{proposal_->fit.T_world_object, chosen_};
  if (tool_ != Tool::None) return std::nullopt;
  for (const auto& o : objects_)
    if (o.instance_id == selected_) return EditTarget{o.T_world_object, o.object};
  return std::nullopt;
}

Eigen::Matrix3d Annotator::frameAxes() const {
  return scene_.T_world_table ? scene_.T_world_table->linear() : Eigen::Matrix3d(Eigen::Matrix3d::Identity());
}

void Annotator::replaceSelectedPose(const Eigen::Isometry3d& T_world_object,
                                    const std::optional<FitStats>& fit) {
  pushHistory();
  std::vector<ObjectInstance> objects = objects_;
  for (auto& o : objects)
    if (o.instance_id == selected_) o.T_world_object = T_world_object, o.fit = fit;
  scene::saveObjects(scene_.path(scene_.files.objects), objects);
  reloadObjects();
}

std::optional<Gizmo> Annotator::gizmo() {
  const std::optional<EditTarget> t = editTarget();
  if (!t || review_) return std::nullopt;
  const Eigen::Isometry3d T = drag_ ? drag_->motion * t->T_world_object : t->T_world_object;
  return makeGizmo(T * model(t->object).centroid, frameAxes(), mapCamera());
}

void Annotator::moveTarget(const Eigen::Isometry3d& motion) {
  const std::optional<EditTarget> t = editTarget();
  if (!t) return setStatus("no proposal or selected object to move");
  const Eigen::Vector3d c = t->T_world_object * model(t->object).centroid;
  char buf[96];
  std::snprintf(buf, sizeof(buf), "moved %.1f mm, turned %.1f deg", (motion * c - c).norm() * 1000,
                Eigen::AngleAxisd(motion.linear()).angle() * 180 / M_PI);
  if (proposal_) {
    proposal_moves_.push_back(proposal_->fit.T_world_object);
    proposal_->fit.T_world_object = motion * proposal_->fit.T_world_object;
    return setStatus(std::string("proposal ") + buf + "; I re-runs ICP from here, Enter accepts, U undoes");
  }
  // The stored fit described the pose before; the objects list shows '-' until ICP runs again.
  replaceSelectedPose(motion * t->T_world_object, std::nullopt);
  setStatus("instance " + std::to_string(selected_) + " " + buf + " (saved; I re-runs ICP, U undoes)");
}

void Annotator::nudge(const Eigen::Vector3d& table_translation_m, double table_yaw_rad) {
  const std::optional<EditTarget> t = editTarget();
  if (!t) return setStatus("no proposal or selected object to nudge");
  const Eigen::Matrix3d R_wt = frameAxes();
  // Turn about the object's own vertical axis through its centroid, move in the table frame.
  const Eigen::Vector3d c = t->T_world_object * model(t->object).centroid;
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.linear() = Eigen::AngleAxisd(table_yaw_rad, R_wt.col(2)).toRotationMatrix();
  M.translation() = c - M.linear() * c + R_wt * table_translation_m;
  moveTarget(M);
}

void Annotator::rerunIcp() {
  const std::optional<EditTarget> t = editTarget();
  if (!t) return setStatus("no proposal or selected object to refine");
  try {
    const align::PoseFit fit = align::refinePose(target_, model(t->object), t->T_world_object);
    if (proposal_) {
      // U after I goes back to the pose ICP started from.
      std::vector<Eigen::Isometry3d> moves = std::move(proposal_moves_);
      moves.push_back(proposal_->fit.T_world_object);
      propose(fit, proposal_->method, "refined from the moved pose");
      proposal_moves_ = std::move(moves);
      return;
    }
    const align::FitQuality& q = fit.quality;
    replaceSelectedPose(fit.T_world_object, FitStats{q.rmse_m, q.inlier_fraction, q.overlap, q.passed, "ICP"});
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "instance %d refined by ICP: RMSE %.2f mm, inliers %.1f %%, overlap %.1f %% -> %s (saved; U undoes)",
                  selected_, q.rmse_m * 1000, 100 * q.inlier_fraction, 100 * q.overlap, q.passed ? "pass" : "FAIL");
    setStatus(buf);
  } catch (const Error& e) {
    setStatus(std::string("ICP failed: ") + e.what());
  }
}

void Annotator::selectInstance(int instance_id) {
  selected_ = instance_id;
  for (const auto& o : objects_)
    if (o.instance_id == instance_id) return setStatus("selected instance " + std::to_string(instance_id) + " (" + o.object + ")");
}

void Annotator::deleteSelected() {
  if (!selected_) return setStatus("select an object first");
  pushHistory();
  const ObjectInstance p = align::removeAlignedObject(scene_, selected_);
  reloadObjects();
  selected_ = 0;
  setStatus("deleted instance " + std::to_string(p.instance_id) + " (saved; U undoes)");
}

void Annotator::renameSelected() {
  if (!selected_ || chosen_.empty()) return setStatus("select an object and choose the new object in the library");
  const ObjectClass& object = library_.get(chosen_);
  pushHistory();
  std::vector<ObjectInstance> objects = objects_;
  for (auto& o : objects)
    if (o.instance_id == selected_) {
      o.object = object.name;
      o.class_id = object.label;
      o.mesh_path = object.mesh_path;
    }
  scene::saveObjects(scene_.path(scene_.files.objects), objects);
  reloadObjects();
  setStatus("instance " + std::to_string(selected_) + " is now " + object.name + " (saved)");
}

void Annotator::save() {
  scene::saveObjects(scene_.path(scene_.files.objects), objects_);
  setStatus("saved " + std::to_string(objects_.size()) + " objects to " + scene_.files.objects);
}

void Annotator::setColorMode(ColorMode mode) {
  if (mode == ColorMode::Confidence && !hasConfidence())
    return setStatus("the scene cloud has no confidence (map.ply from vklabel fuse has it)");
  color_mode_ = mode;
  setStatus(std::string("map colours: ") + colorModeName(mode));
}

void Annotator::cycleColorMode() {
  switch (color_mode_) {
    case ColorMode::Color:
      return setColorMode(ColorMode::Normals);
    case ColorMode::Normals:
      return setColorMode(hasConfidence() ? ColorMode::Confidence : ColorMode::Color);
    case ColorMode::Confidence:
      return setColorMode(ColorMode::Color);
  }
}

void Annotator::setReview(bool on) {
  if (on && !trajectory_) return setStatus("label review needs the scene's trajectory");
  review_ = on;
  resize(width_, height_);
  if (on) setReviewFrame(review_frame_);
}

void Annotator::setReviewFrame(int frame) {
  if (!trajectory_) return;
  review_frame_ = std::clamp(frame, 0, frameCount() - 1);
}

void Annotator::drag(double dx, double dy, int button, double x, double y) {
  const bool mesh = layout_.mesh_visible && layout_.mesh.contains(x, y);
  if (!mesh && !layout_.map.contains(x, y)) return;
  OrbitCamera& c = mesh ? mesh_camera_ : map_camera_;
  const double f = viewIntrinsics(1, mesh ? layout_.mesh.height : layout_.map.height).fy;
  if (button == 1) c.orbit(-dx * 0.01, -dy * 0.01);
  if (button == 2) c.pan(-dx * c.pivot_m / f, -dy * c.pivot_m / f);
}

void Annotator::scroll(double x, double y, double steps) {
  const bool mesh = layout_.mesh_visible && layout_.mesh.contains(x, y);
  (mesh ? mesh_camera_ : map_camera_).zoom(std::pow(0.85, steps));
}

void Annotator::key(const std::string& k) {
  const double s = options_.nudge_m, a = options_.nudge_deg * M_PI / 180.0;
  if (k == "T") return setTool(Tool::Table);
  if (k == "3") return setTool(Tool::ThreeClick);
  if (k == "1") return setTool(Tool::OneClick);
  if (k == "Escape") return setTool(Tool::None);
  if (k == "Enter") return accept();
  if (k == "R") return retry();
  if (k == "U" || k == "Ctrl+Z") return undo();
  if (k == "I") return rerunIcp();
  if (k == "Delete") return deleteSelected();
  if (k == "N") return renameSelected();
  if (k == "S") return save();
  if (k == "M") return cycleColorMode();
  if (k == "H" || k == "F1") return toggleHelp();
  if (k == "V") return setReview(!review_);
  if (k == "[") return setReviewFrame(review_frame_ - 1);
  if (k == "]") return setReviewFrame(review_frame_ + 1);
  if (k == "Left") return nudge({-s, 0, 0}, 0);
  if (k == "Right") return nudge({s, 0, 0}, 0);
  if (k == "Up") return nudge({0, s, 0}, 0);
  if (k == "Down") return nudge({0, -s, 0}, 0);
  if (k == "PageUp") return nudge({0, 0, s}, 0);
  if (k == "PageDown") return nudge({0, 0, -s}, 0);
  if (k == "Q") return nudge({0, 0, 0}, a);
  if (k == "E") return nudge({0, 0, 0}, -a);
}

ViewContent Annotator::mapContent() {
  ViewContent c;
  c.mode = color_mode_;
  c.stable_confidence = options_.stable_confidence;
  // While the gizmo is dragged, what it moves is drawn where it would go.
  const Eigen::Isometry3d drag = drag_ ? drag_->motion : Eigen::Isometry3d::Identity();
  // Placed objects first: their draw index is their pick index (see clickMap).
  for (const auto& o : objects_) {
    const bool selected = o.instance_id == selected_;
    const Eigen::Isometry3d moving = selected && !proposal_ ? drag : Eigen::Isometry3d::Identity();
    c.meshes.push_back({meshId(o.mesh_path), moving * o.T_world_object,
                        objectColor(o.instance_id, selected ? 0.5f : 1.0f)});
  }
  if (scene_.T_world_table && tool_ == Tool::Table) c.meshes.push_back({table_mesh_, *scene_.T_world_table, {0.2f, 0.6f, 1.0f, 0.35f}});
  if (proposal_)
    c.meshes.push_back({meshId(library_.get(chosen_).mesh_path), drag * proposal_->fit.T_world_object,
                        proposal_->fit.quality.passed ? Eigen::Vector4f(0.2f, 1.0f, 0.3f, 0.55f)
                                                      : Eigen::Vector4f(1.0f, 0.4f, 0.2f, 0.55f)});
  c.markers.push_back({scene_clicks_, {1.0f, 0.9f, 0.1f}, 6.0f});
  if (const std::optional<Gizmo> g = gizmo())
    c.lines = gizmoLines(*g, drag_ ? std::optional<GizmoHandle>(drag_->handle) : std::nullopt);
  return c;
}

ViewContent Annotator::meshContent() {
  ViewContent c;
  c.show_map = false;
  c.meshes.push_back({meshId(library_.get(chosen_).mesh_path), Eigen::Isometry3d::Identity(), {0.75f, 0.75f, 0.7f, 1.0f}});
  c.markers.push_back({model_clicks_, {1.0f, 0.9f, 0.1f}, 6.0f});
  return c;
}

void Annotator::renderViews() {
  if (review_) return renderReview();
  if (map_view_) map_view_->render(*scene_gpu_, mapCamera(), mapContent());
  if (layout_.mesh_visible && mesh_view_) mesh_view_->render(*scene_gpu_, meshCamera(), meshContent());
}

void Annotator::renderReview() {
  if (!log_) {
    io::LogOptions lo;
    if (!scene_.files.camera.empty()) lo.camera_file = scene_.path(scene_.files.camera);
    log_ = io::openLog(scene_.path(scene_.files.log), lo);
    VKL_CHECK(log_->size() == trajectory_->size())
        << scene_.files.trajectory << " has " << trajectory_->size() << " poses for " << log_->size()
        << " log frames; label review needs one pose per frame";
    labels_ = std::make_unique<render::LabelRenderer>(ctx_, render::LabelRendererConfig{.intrinsics = log_->camera().intrinsics});
    label_mesh_ids_.clear();
  }
  const Frame frame = log_->read(size_t(review_frame_));
  std::vector<render::RenderItem> items;
  for (const auto& o : objects_) {
    auto it = label_mesh_ids_.find(o.mesh_path);
    if (it == label_mesh_ids_.end()) it = label_mesh_ids_.emplace(o.mesh_path, labels_->addMesh(*meshes_.get(o.mesh_path))).first;
    items.push_back({it->second, o.T_world_object, uint16_t(o.class_id), uint16_t(o.instance_id)});
  }
  const LabelFrame lf =
      labels_->renderOne(trajectory_->poses[size_t(review_frame_)].T_world_camera, items, &frame.depth, false);
  const ImageRgb8 overlay = exporters::colorLabels(lf.instance_ids, frame.color.empty() ? nullptr : &frame.color);
  if (!review_image_ || int(review_image_->width()) != overlay.width || int(review_image_->height()) != overlay.height)
    review_image_ = std::make_unique<gpu::Image2D>(ctx_, uint32_t(overlay.width), uint32_t(overlay.height),
                                                   VK_FORMAT_R8G8B8A8_UNORM);
  std::vector<uint8_t> rgba(overlay.pixels() * 4, 255);
  for (size_t i = 0; i < overlay.pixels(); ++i)
    for (int c = 0; c < 3; ++c) rgba[i * 4 + c] = overlay.data[i * 3 + c];
  review_image_->upload(rgba.data(), rgba.size());
}

}  // namespace vklabel::gui
