#pragma once
// Alignment results in the scene folder: each accepted pose becomes a new instance in the scene's
// objects file (atomic rewrite that keeps the earlier alignments); the table frame goes to
// scene.yaml. Shared by `vklabel align` and the GUI.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/align/quality.h"
#include "core/scene/scene.h"
#include "core/types/object.h"

namespace vklabel::align {

// The smallest instance id (1..65535) not used by `objects`; throws when all are taken.
int nextInstanceId(const std::vector<ObjectInstance>& objects);

// Appends the object with a new instance id and writes the objects file; returns what was added.
ObjectInstance addAlignedObject(const scene::Scene& scene, const ObjectClass& object,
                                const Eigen::Isometry3d& T_world_object, const FitQuality& quality,
                                const std::string& method);

// Removes one instance; throws naming the ids present when there is no such instance.
ObjectInstance removeAlignedObject(const scene::Scene& scene, int instance_id);

// Stores the table-up frame in scene.yaml (atomic), keeping everything else.
void saveTableFrame(const scene::Scene& scene, const Eigen::Isometry3d& T_world_table);

}  // namespace vklabel::align
