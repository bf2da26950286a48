#pragma once
// `vklabel mesh SCENE --object NAME ...`: cut a scanned object out of the scene mesh and add it to
// an object library (core/mesh/object_cutout.h, docs/meshing.md "Scanning your own objects").
// The options and the run are here so that the mesh command only has to register and call them.
#include <CLI/CLI.hpp>
#include <memory>
#include <optional>
#include <string>

#include "core/mesh/object_cutout.h"
#include "core/scene/scene.h"
#include "core/types/mesh.h"

namespace vklabel::cli {

struct MeshObjectOptions {
  std::string object;     // --object NAME; empty: no object is cut out
  std::string click;      // --click x,y,z (world, metres)
  double radius_m = mesh::CutoutCrop{}.radius_m;
  std::string box;        // --box x0,y0,z0,x1,y1,z1 (table frame, metres)
  std::string library;    // --library: folder or .yaml; empty = the scene's library
  size_t triangles = mesh::SimplifyOptions{}.target_triangles;  // 0 = keep all
  double max_error_m = mesh::SimplifyOptions{}.max_error_m;
  double table_clearance_m = mesh::CutoutOptions{}.table_clearance_m;
  std::string format = "ply";  // ply | obj
  std::optional<int> label;    // default: one above the largest in the library
  std::string class_name;
};

// Registers --object, --click, --radius, --box, --library, --triangles, --simplify-error,
// --table-clearance, --object-format, --object-label and --class-name on `app`.
void addMeshObjectOptions(CLI::App& app, std::shared_ptr<MeshObjectOptions> options);

// Cuts options.object out of scene_mesh (world frame, metres) using the scene's table frame and
// adds it to the library (recorded in scene.yaml when the scene has none); prints what it did. Returns the exit status (0). Throws, naming the
// option or file and the fix, on bad input (no table frame, no crop, no library, a taken name).
int runMeshObject(const MeshObjectOptions& options, const scene::Scene& scene, const Mesh& scene_mesh);

}  // namespace vklabel::cli
