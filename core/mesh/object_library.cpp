#include "core/mesh/object_library.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>

#include "core/io/files.h"
#include "core/io/text_parse.h"
#include "core/mesh/detail/helpers.h"
#include "core/mesh/geometry.h"
#include "core/mesh/mesh_io.h"
#include "core/types/error.h"

namespace vklabel::mesh {
namespace fs = std::filesystem;

namespace {

constexpr int kMaxLabel = 65535;  // label images are uint16; 0 is background

std::string absoluteNormal(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

}  // namespace

const char* symmetryName(Symmetry s) {
  switch (s) {
    case Symmetry::None: return "none";
    case Symmetry::Discrete: return "discrete";
    case Symmetry::Continuous: return "continuous";
  }
  return "none";
}

Symmetry parseSymmetry(std::string_view text, const std::string& what) {
  for (Symmetry s : {Symmetry::None, Symmetry::Discrete, Symmetry::Continuous})
    if (text == symmetryName(s)) return s;
  VKL_FAIL() << what << ": symmetry '" << text << "' is not one of none, discrete, continuous";
}

ObjectLibrary ObjectLibrary::load(const std::string& path) {
  const std::string text = io::readTextFile(path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    VKL_FAIL() << path << ":" << e.mark.line + 1 << ": YAML syntax error: " << e.msg;
  }
  VKL_CHECK(root.IsMap() && root.size() > 0)
      << path << ": expected a map of objects 'name: {mesh: path, label: id}'";
  ObjectLibrary lib;
  lib.source_ = path;
  const fs::path dir = fs::path(path).parent_path();
  for (const auto& kv : root) {
    const std::string name = kv.first.Scalar();
    const std::string where = path + ":" + std::to_string(kv.first.Mark().line + 1) + ": object '" + name + "'";
    VKL_CHECK(kv.second.IsMap()) << where << ": expected a map with mesh and label";
    ObjectClass obj;
    obj.name = name;
    bool has_mesh = false, has_label = false;
    for (const auto& field : kv.second) {
      const std::string key = field.first.Scalar();
      const std::string at = path + ":" + std::to_string(field.first.Mark().line + 1) + ": object '" + name + "'";
      VKL_CHECK(field.second.IsScalar()) << at << ": '" << key << "' must be a single value";
      const std::string value = field.second.Scalar();
      if (key == "mesh") {
        VKL_CHECK(!value.empty()) << at << ": empty mesh path";
        obj.mesh_path = absoluteNormal(fs::path(value).is_absolute() ? fs::path(value) : dir / value);
        has_mesh = true;
      } else if (key == "label") {
        VKL_CHECK(io::parseNumber(value, obj.label)) << at << ": label '" << value << "' is not an integer";
        has_label = true;
      } else if (key == "class_name") {
        obj.class_name = value;
      } else if (key == "symmetry") {
        obj.symmetry = parseSymmetry(value, at);
      } else {
        VKL_FAIL() << at << ": unknown key '" << key << "' (expected mesh, label, class_name, symmetry)";
      }
    }
    VKL_CHECK(has_mesh) << where << ": missing 'mesh'";
    VKL_CHECK(has_label) << where << ": missing 'label'";
    lib.add(std::move(obj), where);
  }
  return lib;
}

ObjectLibrary ObjectLibrary::fromFolder(const std::string& dir) {
  std::error_code ec;
  VKL_CHECK(fs::is_directory(dir, ec)) << dir << ": no such folder";
  std::vector<fs::path> subdirs;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (e.is_directory() && e.path().filename().string().front() != '.') subdirs.push_back(e.path());
  std::sort(subdirs.begin(), subdirs.end());
  VKL_CHECK(!subdirs.empty()) << dir << ": no object folders (<name>/textured.obj)";
  ObjectLibrary lib;
  lib.source_ = dir;
  for (const fs::path& sub : subdirs) {
    fs::path mesh = sub / "textured.obj";
    if (!fs::exists(mesh, ec)) mesh = sub / "google_16k" / "textured.obj";
    VKL_CHECK(fs::exists(mesh, ec)) << sub.string() << ": no textured.obj (or google_16k/textured.obj)";
    ObjectClass obj;
    obj.name = sub.filename().string();
    obj.mesh_path = absoluteNormal(mesh);
    obj.label = int(lib.size()) + 1;
    lib.add(std::move(obj), dir);
  }
  return lib;
}

void ObjectLibrary::add(ObjectClass object) {
  const std::string where = source_ + ": object '" + object.name + "'";
  add(std::move(object), where);
}

void ObjectLibrary::add(ObjectClass object, const std::string& where) {
  VKL_CHECK(!object.name.empty()) << where << ": empty object name";
  VKL_CHECK(!find(object.name)) << where << ": object '" << object.name << "' appears twice";
  VKL_CHECK(object.label >= 1 && object.label <= kMaxLabel)
      << where << ": label " << object.label << " out of range (1.." << kMaxLabel << ")";
  if (const ObjectClass* other = findLabel(object.label))
    VKL_FAIL() << where << ": label " << object.label << " already used by object '" << other->name << "'";
  std::error_code ec;
  VKL_CHECK(fs::is_regular_file(object.mesh_path, ec)) << where << ": mesh file '" << object.mesh_path << "' not found";
  object.mesh_path = absoluteNormal(object.mesh_path);
  if (object.class_name.empty()) object.class_name = object.name;
  objects_.push_back(std::move(object));
}

const ObjectClass* ObjectLibrary::find(std::string_view name) const {
  const auto it = std::find_if(objects_.begin(), objects_.end(), [&](const ObjectClass& o) { return o.name == name; });
  return it == objects_.end() ? nullptr : &*it;
}

const ObjectClass* ObjectLibrary::findLabel(int label) const {
  const auto it = std::find_if(objects_.begin(), objects_.end(), [&](const ObjectClass& o) { return o.label == label; });
  return it == objects_.end() ? nullptr : &*it;
}

const ObjectClass& ObjectLibrary::get(std::string_view name) const {
  if (const ObjectClass* o = find(name)) return *o;
  std::string known;
  for (const ObjectClass& o : objects_) known += (known.empty() ? "" : ", ") + o.name;
  VKL_FAIL() << source_ << ": unknown object '" << name << "' (known: " << known << ")";
}

void ObjectLibrary::save(const std::string& path) const {
  const fs::path dir = fs::path(absoluteNormal(path)).parent_path();
  YAML::Emitter out;
  out << YAML::Comment("vklabel object library: LabelFusion object_data.yaml + class_name, symmetry");
  out << YAML::BeginMap;
  for (const ObjectClass& o : objects_) {
    // Relative paths keep the library valid when its folder moves with the meshes.
    const fs::path rel = fs::path(o.mesh_path).lexically_relative(dir);
    out << YAML::Key << o.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "mesh" << YAML::Value << (rel.empty() ? o.mesh_path : rel.generic_string());
    out << YAML::Key << "label" << YAML::Value << o.label;
    if (o.class_name != o.name) out << YAML::Key << "class_name" << YAML::Value << o.class_name;
    if (o.symmetry != Symmetry::None) out << YAML::Key << "symmetry" << YAML::Value << symmetryName(o.symmetry);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  VKL_CHECK(out.good()) << path << ": cannot write the library: " << out.GetLastError();
  const std::string text = std::string(out.c_str()) + "\n";
  io::writeFileAtomic(path, text.data(), text.size());
}

std::shared_ptr<const Mesh> MeshCache::get(const std::string& path, std::vector<std::string>* warnings) {
  const std::string key = absoluteNormal(path);
  std::lock_guard lock(mutex_);
  if (const auto it = meshes_.find(key); it != meshes_.end()) return it->second;
  std::vector<std::string> local;
  auto mesh = std::make_shared<const Mesh>(loadMesh(path, &local));
  if (auto w = unitWarning(*mesh)) local.push_back(path + ": " + *w);
  if (warnings) warnings->insert(warnings->end(), local.begin(), local.end());
  meshes_.emplace(key, mesh);
  return mesh;
}

size_t MeshCache::size() const {
  std::lock_guard lock(mutex_);
  return meshes_.size();
}

}  // namespace vklabel::mesh
