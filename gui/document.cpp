#include "gui/document.h"

#include <cstdio>
#include <filesystem>

#include "core/align/scene_objects.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/mesh_io.h"
#include "core/types/error.h"

namespace vklabel::gui {

namespace fs = std::filesystem;

Document::Document(const std::string& scene_folder, const align::SceneCloudOptions& cloud_options)
    : scene_(scene::loadScene(scene_folder)) {
  library_ = mesh::ObjectLibrary::load(scene::libraryPath(scene_));
  std::string source;
  cloud_ = align::loadSceneCloud(scene_, cloud_options, &source);
  std::fprintf(stderr, "vklabel-annotate: scene cloud from %s\n", source.c_str());
  if (!scene_.files.mesh.empty()) {
    // Only shown, never needed: a missing file is a warning.
    const std::string path = scene_.path(scene_.files.mesh);
    if (fs::exists(path))
      scene_mesh_ = std::make_shared<const Mesh>(mesh::loadMesh(path));
    else
      std::fprintf(stderr, "vklabel-annotate: warning: %s (scene.yaml 'mesh') not found; no scene mesh to show\n",
                   path.c_str());
  }
  const std::string traj = scene_.path(scene_.files.trajectory);
  if (fs::exists(traj)) trajectory_ = io::readTrajectory(traj);
  reloadObjects();
  updateTarget();
}

const ObjectInstance* Document::object(int instance_id) const {
  for (const auto& o : objects_)
    if (o.instance_id == instance_id) return &o;
  return nullptr;
}

const align::ModelCloud& Document::model(const std::string& name) {
  auto it = models_.find(name);
  if (it != models_.end()) return it->second;
  return models_.emplace(name, align::makeObjectModel(library_.get(name), *mesh(name))).first->second;
}

std::shared_ptr<const Mesh> Document::mesh(const std::string& name) {
  std::vector<std::string> warnings;
  auto m = meshes_.get(library_.get(name), &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "vklabel-annotate: warning: %s\n", w.c_str());
  return m;
}

void Document::setTable(const Eigen::Isometry3d& T_world_table) {
  pushHistory();
  align::saveTableFrame(scene_, T_world_table);
  scene_.T_world_table = T_world_table;
  updateTarget();
}

ObjectInstance Document::addObject(const std::string& name, const align::PoseFit& fit,
                                        const std::string& method) {
  pushHistory();
  const ObjectInstance p =
      align::addAlignedObject(scene_, library_.get(name), fit.T_world_object, fit.quality, method);
  reloadObjects();
  return p;
}

ObjectInstance Document::removeObject(int instance_id) {
  pushHistory();
  const ObjectInstance p = align::removeAlignedObject(scene_, instance_id);
  reloadObjects();
  return p;
}

void Document::setPose(int instance_id, const Eigen::Isometry3d& T_world_object,
                       const std::optional<FitStats>& fit) {
  pushHistory();
  std::vector<ObjectInstance> objects = objects_;
  for (auto& o : objects)
    if (o.instance_id == instance_id) o.T_world_object = T_world_object, o.fit = fit;
  saveObjects(objects);
}

void Document::setObject(int instance_id, const ObjectClass& object) {
  pushHistory();
  std::vector<ObjectInstance> objects = objects_;
  for (auto& o : objects)
    if (o.instance_id == instance_id) {
      o.object = object.name;
      o.class_id = object.label;
      o.mesh_path = object.mesh_path;
    }
  saveObjects(objects);
}

bool Document::undo() {
  if (history_.empty()) return false;
  const History& h = history_.back();
  const bool same_table = h.T_world_table.has_value() == scene_.T_world_table.has_value() &&
                          (!h.T_world_table || h.T_world_table->isApprox(*scene_.T_world_table));
  scene::saveObjects(scene_.path(scene_.files.objects), h.objects);
  if (!same_table) {
    scene::Scene s = scene::loadScene(scene_.folder);
    s.T_world_table = h.T_world_table;
    scene::saveScene(s);
    scene_.T_world_table = h.T_world_table;
    updateTarget();
  }
  reloadObjects();
  history_.pop_back();
  return true;
}

void Document::save() { scene::saveObjects(scene_.path(scene_.files.objects), objects_); }

void Document::pushHistory() { history_.push_back({objects_, scene_.T_world_table}); }

void Document::saveObjects(const std::vector<ObjectInstance>& objects) {
  scene::saveObjects(scene_.path(scene_.files.objects), objects);
  reloadObjects();
}

void Document::reloadObjects() {
  const std::string path = scene_.path(scene_.files.objects);
  objects_ = fs::exists(path) ? scene::loadObjects(path) : std::vector<ObjectInstance>{};
}

void Document::updateTarget() { target_ = align::makeTarget(cloud_, scene_.T_world_table); }

}  // namespace vklabel::gui
