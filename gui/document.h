#pragma once
// The scene being annotated: the scene folder's files (scene.yaml with the table frame, the
// objects file), its cloud, its triangle mesh when scene.yaml has one (`vklabel mesh`) and the alignment target made from it, the trajectory, the object
// library with its meshes and model clouds, and the undo history. Every edit is saved at once,
// atomically (align::addAlignedObject and friends, the calls `vklabel align` makes), and is one
// undo step, so a crash loses nothing and an undo rewrites the files as they were.
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/align/cloud.h"
#include "core/align/model.h"
#include "core/align/refine.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "core/types/trajectory.h"

namespace vklabel::gui {

class Document {
 public:
  Document(const std::string& scene_folder, const align::SceneCloudOptions& cloud_options);

  const scene::Scene& scene() const { return scene_; }
  const mesh::ObjectLibrary& library() const { return library_; }
  const align::SceneCloud& cloud() const { return cloud_; }
  // scene.yaml's `mesh` (world frame), loaded once; nullptr when there is none.
  const Mesh* sceneMesh() const { return scene_mesh_.get(); }
  bool hasConfidence() const { return !cloud_.confidences.empty(); }
  // What alignment fits against (align::makeTarget of the cloud and the table frame).
  const align::AlignTarget& target() const { return target_; }
  const std::optional<Trajectory>& trajectory() const { return trajectory_; }
  int frameCount() const { return trajectory_ ? int(trajectory_->size()) : 0; }
  const std::vector<ObjectInstance>& objects() const { return objects_; }
  const ObjectInstance* object(int instance_id) const;  // nullptr when not placed

  // Model clouds and meshes (in metres: the library's scale applied) by library name, each loaded once.
  const align::ModelCloud& model(const std::string& name);
  std::shared_ptr<const Mesh> mesh(const std::string& name);

  // --- edits: each saved at once and one undo step ---
  void setTable(const Eigen::Isometry3d& T_world_table);
  ObjectInstance addObject(const std::string& name, const align::PoseFit& fit, const std::string& method);
  ObjectInstance removeObject(int instance_id);
  // fit: of the new pose, or none when it was moved by hand (the stored fit described the old one).
  void setPose(int instance_id, const Eigen::Isometry3d& T_world_object, const std::optional<FitStats>& fit);
  void setObject(int instance_id, const ObjectClass& object);  // what the instance is; pose kept
  // Restores the files as they were before the last edit; false when there is none.
  bool undo();

  // Writes the objects file again (not an edit).
  void save();

 private:
  struct History {
    std::vector<ObjectInstance> objects;
    std::optional<Eigen::Isometry3d> T_world_table;
  };
  void pushHistory();
  void saveObjects(const std::vector<ObjectInstance>& objects);
  void reloadObjects();
  void updateTarget();

  scene::Scene scene_;
  mesh::ObjectLibrary library_;
  mesh::MeshCache meshes_;
  align::SceneCloud cloud_;
  std::shared_ptr<const Mesh> scene_mesh_;
  align::AlignTarget target_;
  std::optional<Trajectory> trajectory_;
  std::vector<ObjectInstance> objects_;
  std::map<std::string, align::ModelCloud> models_;  // by library name
  std::vector<History> history_;
};

}  // namespace vklabel::gui
