#pragma once
// The object library: which mesh and label each object class has. The file is LabelFusion's
// object_data.yaml (a map `name: {mesh: path, label: int}`) plus our optional `scale`,
// `class_name`, `symmetry` and its data (`symmetry_axis`, `symmetry_offset`,
// `symmetry_transforms`); see docs/meshes.md.
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types/mesh.h"
#include "core/types/object.h"

namespace vklabel::mesh {

// "none" / "discrete" / "continuous"; parseSymmetry throws for anything else (`what` starts the
// message, e.g. "lib.yaml:4: object 'mug'").
const char* symmetryName(Symmetry s);
Symmetry parseSymmetry(std::string_view text, const std::string& what);
// The object's symmetries in its mesh's frame, metres: the library's, with a continuous axis
// that has no symmetry_offset placed through the centre of the mesh's bounding box.
ObjectSymmetries objectSymmetries(const ObjectClass& object, const Mesh& mesh);

class ObjectLibrary {
 public:
  ObjectLibrary() = default;

  // Reads a library file; mesh paths resolve relative to its folder and must exist (the meshes
  // themselves are loaded later, by MeshCache). Labels must be unique and in 1..65535.
  static ObjectLibrary load(const std::string& path);
  // One object per mesh in `dir`, labelled 1..N in sorted name order: a subfolder <name>/ holding
  // textured.obj, google_16k/textured.obj (the YCB download layout) or exactly one mesh file, or a
  // loose <name>.obj|ply|stl|vtp. For the 21 YCB-Video objects that is exactly the YCB-Video class
  // numbering. A subfolder without a mesh is an error, so the numbering never shifts silently;
  // hidden entries and other files are skipped. `scale` is set on every entry.
  static ObjectLibrary fromFolder(const std::string& dir, std::optional<double> scale = std::nullopt);

  // Writes the library; mesh paths are written relative to the new file's folder.
  void save(const std::string& path) const;

  // Adds an object after the same checks as load(); mesh_path is made absolute.
  void add(ObjectClass object);

  const ObjectClass* find(std::string_view name) const;  // nullptr when absent
  const ObjectClass* findLabel(int label) const;         // nullptr when absent
  // Like find(), but throws "<library>: unknown object 'x' (known: a, b, ...)".
  const ObjectClass& get(std::string_view name) const;

  const std::vector<ObjectClass>& objects() const { return objects_; }  // file order
  size_t size() const { return objects_.size(); }
  bool empty() const { return objects_.empty(); }
  const std::string& source() const { return source_; }  // file or folder it came from

 private:
  // `where` prefixes error messages ("lib.yaml:7" or a folder).
  void add(ObjectClass object, const std::string& where);

  std::vector<ObjectClass> objects_;
  std::string source_ = "object library";
};

// A library named on a command line: the YAML file itself, or a folder holding object_data.yaml.
std::string libraryFile(const std::string& file_or_folder);

// An entry as added to a library file, and its mesh as align and render load it (metres).
struct AddedObject {
  ObjectClass object;
  Mesh mesh;
};

// `vklabel library add`: adds `object` to the library file (created when missing). Label 0 takes
// one above the largest in use. A name or label the library has already is refused, naming the
// file and the fix. The mesh is loaded as align and render will (loadObjectMesh; its warnings go
// to *warnings) before the file is saved, so a broken mesh never enters the library.
AddedObject addToLibrary(const std::string& library_file, ObjectClass object,
                         std::vector<std::string>* warnings = nullptr);

// `vklabel mesh --object`: writes `mesh` (metres) next to the library file as
// <name>/<name>.<extension> (extension "ply" or "obj", saveMesh; an older file there is replaced)
// and adds it with addToLibrary. object.mesh_path and object.scale are set here. The name and
// label are checked before anything is written.
AddedObject addMeshToLibrary(const std::string& library_file, ObjectClass object, const Mesh& mesh,
                             const std::string& extension = "ply", std::vector<std::string>* warnings = nullptr);

// A library object's mesh in metres: loadMesh, then the entry's scale. Without a scale, a mesh
// more than 5 m across is refused with a message that names the object and suggests
// 'scale: 0.001' (a millimetre mesh would otherwise fail much later, in sampling or rendering).
// Mesh::name is the object name; loader and unit warnings go to *warnings.
Mesh loadObjectMesh(const ObjectClass& object, std::vector<std::string>* warnings = nullptr);

// Loads each mesh file once and hands out shared read-only copies. Thread-safe.
class MeshCache {
 public:
  // The mesh at `path` (loadMesh). On the first load only, loader warnings and the unit warning
  // are appended to *warnings; later calls return the cached mesh silently.
  std::shared_ptr<const Mesh> get(const std::string& path, std::vector<std::string>* warnings = nullptr);
  // A library object's mesh in metres (loadObjectMesh), once per file and scale.
  std::shared_ptr<const Mesh> get(const ObjectClass& object, std::vector<std::string>* warnings = nullptr);
  size_t size() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const Mesh>> meshes_;  // by absolute normalised path
};

}  // namespace vklabel::mesh
