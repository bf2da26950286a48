#include "core/align/scene_objects.h"

#include <set>
#include <sstream>

#include "core/types/error.h"

namespace vklabel::align {

int nextInstanceId(const std::vector<ObjectInstance>& objects) {
  std::set<int> used;
  for (const auto& o : objects) used.insert(o.instance_id);
  for (int id = 1; id <= 65535; ++id)
    if (!used.count(id)) return id;
  VKL_FAIL() << "all 65535 instance ids are in use";
}

ObjectInstance addAlignedObject(const scene::Scene& scene, const ObjectClass& object,
                                const Eigen::Isometry3d& T_world_object, const FitQuality& quality,
                                const std::string& method) {
  const std::string path = scene.path(scene.files.objects);
  std::vector<ObjectInstance> objects = scene::loadObjects(path);
  ObjectInstance p;
  p.object = object.name;
  p.class_id = object.label;
  p.instance_id = nextInstanceId(objects);
  p.T_world_object = T_world_object;
  p.mesh_path = object.mesh_path;
  p.fit = FitStats{quality.rmse_m, quality.inlier_fraction, quality.overlap, quality.passed, method};
  objects.push_back(p);
  scene::saveObjects(path, objects);
  return p;
}

ObjectInstance removeAlignedObject(const scene::Scene& scene, int instance_id) {
  const std::string path = scene.path(scene.files.objects);
  std::vector<ObjectInstance> objects = scene::loadObjects(path);
  for (auto it = objects.begin(); it != objects.end(); ++it)
    if (it->instance_id == instance_id) {
      const ObjectInstance removed = *it;
      objects.erase(it);
      scene::saveObjects(path, objects);
      return removed;
    }
  std::ostringstream ids;
  for (const auto& o : objects) ids << (ids.tellp() > 0 ? ", " : "") << o.instance_id;
  VKL_FAIL() << path << ": no instance " << instance_id << " (present: " << (objects.empty() ? "none" : ids.str())
             << ")";
}

void saveTableFrame(const scene::Scene& scene, const Eigen::Isometry3d& T_world_table) {
  scene::Scene s = scene::loadScene(scene.folder);  // the file as it is now, not as we read it earlier
  s.T_world_table = T_world_table;
  scene::saveScene(s);
}

}  // namespace vklabel::align
