// vklabel library init|add|list|use: make, extend and inspect an object library
// (object_data.yaml, core/mesh/object_library.h) and attach it to a scene.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "core/mesh/geometry.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "core/types/error.h"
#include "tools/vklabel/commands.h"
#include "tools/vklabel/scene_library.h"

namespace vklabel::cli {

namespace {

namespace fs = std::filesystem;

// Loads the mesh as align and render will (scale applied), so a bad mesh fails here, not later.
Mesh checkMesh(const ObjectClass& object) {
  std::vector<std::string> warnings;
  Mesh m = mesh::loadObjectMesh(object, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "vklabel library: warning: %s\n", w.c_str());
  return m;
}

struct LibraryOptions {
  std::string lib, meshes, scene, name, mesh, class_name;
  std::optional<double> scale;
  std::optional<int> label;
  bool force = false;
};

void init(const LibraryOptions& o) {
  const fs::path file = fs::path(o.lib) / "object_data.yaml";
  std::error_code ec;
  VKL_CHECK(o.force || !fs::exists(file, ec))
      << file.string() << ": exists; add objects with 'vklabel library add " << o.lib
      << " NAME MESH', or pass --force to replace it";
  const mesh::ObjectLibrary lib = mesh::ObjectLibrary::fromFolder(o.meshes, o.scale);
  for (const ObjectClass& c : lib.objects()) {
    const Mesh m = checkMesh(c);
    std::printf("%5d  %-28s %s (%zu triangles)\n", c.label, c.name.c_str(), c.mesh_path.c_str(), m.triangles.size());
  }
  fs::create_directories(o.lib);
  lib.save(file.string());
  std::printf("wrote %s: %zu objects, labels 1..%zu in sorted name order\n", file.string().c_str(), lib.size(),
              lib.size());
  if (!o.scene.empty()) useLibrary(o.scene, file.string());
}

void add(const LibraryOptions& o) {
  const std::string file = mesh::libraryFile(o.lib);
  std::error_code ec;
  VKL_CHECK(fs::is_regular_file(o.mesh, ec))
      << o.mesh << ": no such mesh file; give the path of object '" << o.name << "''s .obj, .ply, .stl or .vtp";
  ObjectClass c;
  c.name = o.name;
  c.mesh_path = fs::absolute(o.mesh).lexically_normal().string();
  c.class_name = o.class_name;
  c.scale = o.scale;
  c.label = o.label.value_or(0);  // 0: the next free label
  std::vector<std::string> warnings;
  const mesh::AddedObject added = mesh::addToLibrary(file, c, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "vklabel library: warning: %s\n", w.c_str());
  std::printf("added %s (label %d, %zu triangles) to %s\n", c.name.c_str(), added.object.label,
              added.mesh.triangles.size(), file.c_str());
}

void list(const LibraryOptions& o) {
  const std::string file = mesh::libraryFile(o.lib);
  const mesh::ObjectLibrary lib = mesh::ObjectLibrary::load(file);
  std::printf("%-28s %5s  %-8s %-10s %9s  %-22s %s\n", "name", "label", "scale", "symmetry", "triangles",
              "extent_m", "mesh");
  int failed = 0;
  for (const ObjectClass& c : lib.objects()) {
    char scale[32] = "-";
    if (c.scale) std::snprintf(scale, sizeof scale, "%g", *c.scale);
    std::printf("%-28s %5d  %-8s %-10s ", c.name.c_str(), c.label, scale, mesh::symmetryName(c.symmetry));
    try {
      const Mesh m = mesh::loadObjectMesh(c);
      const Eigen::Vector3f e = mesh::bounds(m).extent();
      char extent[64];
      std::snprintf(extent, sizeof extent, "%.3f x %.3f x %.3f", e.x(), e.y(), e.z());
      std::printf("%9zu  %-22s %s\n", m.triangles.size(), extent, c.mesh_path.c_str());
    } catch (const Error& e) {
      std::printf("%9s  %-22s %s\n  error: %s\n", "-", "-", c.mesh_path.c_str(), e.what());
      ++failed;
    }
  }
  VKL_CHECK(failed == 0) << file << ": " << failed << " of " << lib.size() << " meshes cannot be loaded (see above)";
}

}  // namespace

void registerLibrary(CLI::App& app, const GlobalOptions&) {
  auto o = std::make_shared<LibraryOptions>();
  CLI::App* library = app.add_subcommand(
      "library", "Make, extend and list an object library (LabelFusion object_data.yaml: mesh and label per "
                 "object, plus scale, class_name, symmetry; docs/meshes.md) and attach it to a scene");
  library->require_subcommand(1);
  const auto scale_option = [&](CLI::App* sub) {
    sub->add_option("--scale", o->scale,
                    "Mesh units to metres, written as the 'scale' key (0.001 for millimetre meshes); "
                    "default: none, the meshes are metres")
        ->check(CLI::PositiveNumber);
  };

  CLI::App* init_cmd = library->add_subcommand(
      "init", "Write LIB_DIR/object_data.yaml from a folder of meshes: one subfolder per object (textured.obj, "
              "google_16k/textured.obj or its one mesh file) or loose NAME.obj|ply|stl|vtp files; labels 1..N in "
              "sorted name order");
  init_cmd->add_option("LIB_DIR", o->lib, "Folder to write object_data.yaml into (created if missing)")->required();
  init_cmd->add_option("--meshes", o->meshes, "Folder of object meshes")->required();
  scale_option(init_cmd);
  init_cmd->add_option("--scene", o->scene, "Also set the library in this scene folder's scene.yaml");
  init_cmd->add_flag("--force", o->force, "Replace an existing object_data.yaml");
  init_cmd->callback([o] { init(*o); });

  CLI::App* add_cmd = library->add_subcommand("add", "Add one object to a library (created if missing)");
  add_cmd->add_option("LIB", o->lib, "object_data.yaml, or the folder holding it")->required();
  add_cmd->add_option("NAME", o->name, "Object name (the library key, used by align --object)")->required();
  add_cmd->add_option("MESH", o->mesh, "Mesh file (.obj, .ply, .stl, .vtp)")->required();
  add_cmd->add_option("--label", o->label, "Label value 1..65535; default: one above the largest in the library")
      ->check(CLI::Range(1, 65535));
  scale_option(add_cmd);
  add_cmd->add_option("--class-name", o->class_name, "Human-readable class name; default: NAME");
  add_cmd->callback([o] { add(*o); });

  CLI::App* list_cmd = library->add_subcommand(
      "list", "List a library's objects: name, label, scale, symmetry, triangles, extent (metres, scale applied), mesh");
  list_cmd->add_option("LIB", o->lib, "object_data.yaml, or the folder holding it")->required();
  list_cmd->callback([o] { list(*o); });

  CLI::App* use_cmd = library->add_subcommand("use", "Set the object library of an existing scene (scene.yaml)");
  use_cmd->add_option("SCENE", o->scene, "Scene folder")->required();
  use_cmd->add_option("LIB", o->lib, "object_data.yaml, or the folder holding it")->required();
  use_cmd->callback([o] { useLibrary(o->scene, mesh::libraryFile(o->lib)); });
}

}  // namespace vklabel::cli
