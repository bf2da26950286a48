#pragma once
// The scene folder: the unit of work on disk (docs/scene.md). Each stage reads and writes its
// own documented file, so any stage can be re-run alone:
//
//   scene.yaml       log path, camera file, trajectory file, objects file, object library
//   camera.yaml      intrinsics and depth scale (optional: else the log's camera)
//   trajectory.txt   TUM format, T_world_camera per log frame (written by fuse / synth)
//   objects.yaml     placed objects: object name, mesh, class id, instance id, T_world_object
//   mesh.ply         the scene's TSDF mesh (written by `vklabel mesh`, optional)
//   labels/          what `vklabel render` writes (one sub-folder per export format)
#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/types/intrinsics.h"
#include "core/types/object.h"
#include "core/types/trajectory.h"

namespace vklabel::io {
class Generation;
}

namespace vklabel::scene {

struct SceneFiles {
  std::string log;         // RGB-D log (any format FrameSource reads)
  std::string camera;      // camera file, empty = the log's own
  std::string trajectory = "trajectory.txt";
  std::string objects = "objects.yaml";
  std::string library;     // object_data.yaml, empty = none
  std::string mesh;        // the scene mesh (`vklabel mesh`: mesh.ply, world frame, metres), empty = none
};

struct Scene {
  std::string folder;  // absolute
  SceneFiles files;
  std::optional<Eigen::Isometry3d> T_world_table;  // table-up frame (z up), set by alignment

  std::string path(const std::string& relative) const;  // resolves against the folder
};

// The object library file of the scene (absolute). Throws, naming the commands that set one
// (`vklabel library use`, `library init --scene`, `fuse --library`), when scene.yaml has none.
std::string libraryPath(const Scene& scene);

// Reads scene.yaml (errors name the file and key). Paths inside are relative to the folder.
Scene loadScene(const std::string& folder);
// Creates the folder if needed and writes scene.yaml atomically.
void saveScene(const Scene& scene);
// For a command that replaces several files of the scene folder as one unit: scene.yaml, and the
// folder's current one as scene.yaml.bak, into the generation (io/generation.h) it commits.
void saveScene(const Scene& scene, io::Generation& generation);

// objects.yaml: a list under `objects:`; pose as `T_world_object` 4x4 row-major, metres.
// Rejects non-rigid poses, ids outside 1..65535 and duplicate instance ids, naming the entry.
std::vector<ObjectInstance> loadObjects(const std::string& path);
void saveObjects(const std::string& path, const std::vector<ObjectInstance>& objects);  // atomic

// Checks a 4x4 matrix is a rigid transform (orthonormal rotation, det +1, last row 0 0 0 1);
// returns the reason when it is not.
std::optional<std::string> rigidityProblem(const Eigen::Matrix4d& M, double tol = 1e-4);

}  // namespace vklabel::scene
