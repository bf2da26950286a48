// Adding objects to a library file: the code behind `vklabel library add` and `vklabel mesh --object`.
#include <algorithm>
#include <filesystem>

#include "core/mesh/mesh_io.h"
#include "core/mesh/object_library.h"
#include "core/types/error.h"

namespace vklabel::mesh {
namespace {

namespace fs = std::filesystem;

ObjectLibrary loadOrEmpty(const std::string& file) {
  std::error_code ec;
  return fs::exists(file, ec) ? ObjectLibrary::load(file) : ObjectLibrary();
}

// Fills in the label and refuses a name or label in use, before anything is written.
void checkNew(const std::string& file, const ObjectLibrary& lib, ObjectClass& object) {
  if (object.label == 0) {
    for (const ObjectClass& e : lib.objects()) object.label = std::max(object.label, e.label);
    ++object.label;
  }
  if (const ObjectClass* other = lib.find(object.name))
    VKL_FAIL() << file << ": object '" << object.name << "' exists (label " << other->label
               << "); pick another name, or edit the file to change it";
  if (const ObjectClass* other = lib.findLabel(object.label))
    VKL_FAIL() << file << ": label " << object.label << " is already used by object '" << other->name
               << "'; pass another --label, or leave it out to take the next free one";
}

AddedObject addChecked(const std::string& file, ObjectLibrary& lib, const ObjectClass& object,
                       std::vector<std::string>* warnings) {
  lib.add(object);
  AddedObject added{.object = *lib.find(object.name), .mesh = {}};
  added.mesh = loadObjectMesh(added.object, warnings);
  lib.save(file);
  return added;
}

}  // namespace

AddedObject addToLibrary(const std::string& library_file, ObjectClass object, std::vector<std::string>* warnings) {
  ObjectLibrary lib = loadOrEmpty(library_file);
  checkNew(library_file, lib, object);
  return addChecked(library_file, lib, object, warnings);
}

AddedObject addMeshToLibrary(const std::string& library_file, ObjectClass object, const Mesh& mesh,
                             const std::string& extension, std::vector<std::string>* warnings) {
  VKL_CHECK(extension == "ply" || extension == "obj")
      << library_file << ": object '" << object.name << "': mesh format '" << extension << "' is not ply or obj";
  // The name becomes a folder and a file name.
  VKL_CHECK(!object.name.empty() && object.name != "." && object.name != ".." &&
            object.name.find_first_of("/\\\n") == std::string::npos && object.name.front() != '.')
      << library_file << ": object name '" << object.name
      << "' cannot name a folder; use letters, digits, '_' or '-' (it must not start with '.')";
  ObjectLibrary lib = loadOrEmpty(library_file);
  checkNew(library_file, lib, object);
  const fs::path folder = fs::absolute(library_file).parent_path() / object.name;
  fs::create_directories(folder);
  object.mesh_path = (folder / (object.name + "." + extension)).lexically_normal().string();
  object.scale.reset();  // written in metres
  saveMesh(object.mesh_path, mesh);
  return addChecked(library_file, lib, object, warnings);
}

}  // namespace vklabel::mesh
