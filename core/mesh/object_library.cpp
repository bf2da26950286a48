#include "core/mesh/object_library.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <optional>
#include <sstream>

#include "core/io/files.h"
#include "core/io/yaml_file.h"
#include "core/io/text_parse.h"
#include "core/mesh/detail/helpers.h"
#include "core/mesh/geometry.h"
#include "core/mesh/mesh_io.h"
#include "core/types/error.h"

namespace vklabel::mesh {
namespace fs = std::filesystem;

namespace {

constexpr int kMaxLabel = 65535;  // label images are uint16; 0 is background
// Larger than any object one labels on a table: a mesh this size is in other units (mm, most likely).
constexpr double kMaxObjectExtent_m = 5.0;

std::string absoluteNormal(const fs::path& p) { return fs::absolute(p).lexically_normal().string(); }

bool isMeshFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".obj" || ext == ".ply" || ext == ".stl" || ext == ".vtp";
}

// The mesh of an object folder: textured.obj, google_16k/textured.obj (the YCB download layout),
// else its only mesh file. Anything else is an error, so the numbering never shifts silently.
fs::path findObjectMesh(const fs::path& folder) {
  std::error_code ec;
  for (const fs::path& p : {folder / "textured.obj", folder / "google_16k" / "textured.obj"})
    if (fs::is_regular_file(p, ec)) return p;
  std::vector<fs::path> found;
  for (const fs::directory_entry& e : fs::directory_iterator(folder))
    if (e.is_regular_file() && isMeshFile(e.path())) found.push_back(e.path());
  VKL_CHECK(!found.empty()) << folder.string()
                            << ": no textured.obj (or google_16k/textured.obj, or one .obj/.ply/.stl/.vtp file); "
                               "add the object's mesh or move the folder out";
  std::sort(found.begin(), found.end());
  VKL_CHECK(found.size() == 1) << folder.string() << ": " << found.size() << " mesh files ('"
                               << found[0].filename().string() << "', '" << found[1].filename().string()
                               << "', ...) and no textured.obj; keep one, or add the object with vklabel library add";
  return found[0];
}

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

namespace {

// The symmetry data keys of one library entry, as read, checked against `symmetry` at the end.
struct SymmetryKeys {
  std::optional<Eigen::Vector3d> axis, offset;
  std::optional<std::vector<Eigen::Isometry3d>> transforms;
  std::string axis_at, offset_at, transforms_at;  // "file:line: object 'x'" of each key

  static bool reads(const std::string& key) {
    return key == "symmetry_axis" || key == "symmetry_offset" || key == "symmetry_transforms";
  }
};

// `count` numbers from a YAML list (`what` names the key for the message).
std::vector<double> numberList(const YAML::Node& node, size_t count, const std::string& at, const std::string& what) {
  VKL_CHECK(node.IsSequence() && node.size() == count)
      << at << ": " << what << " must be a list of " << count << " numbers"
      << (node.IsSequence() ? " (it has " + std::to_string(node.size()) + ")" : "");
  std::vector<double> out(count);
  for (size_t i = 0; i < count; ++i)
    VKL_CHECK(node[i].IsScalar() && io::parseNumber(node[i].Scalar(), out[i]))
        << at << ": " << what << ": element " << i + 1 << " is not a number";
  return out;
}

void readSymmetryKey(SymmetryKeys& keys, const std::string& key, const YAML::Node& value, const std::string& at) {
  if (key == "symmetry_axis" || key == "symmetry_offset") {
    const std::vector<double> v = numberList(value, 3, at, "'" + key + "' ([x, y, z], object frame)");
    const Eigen::Vector3d p(v[0], v[1], v[2]);
    if (key == "symmetry_axis") {
      VKL_CHECK(p.norm() > 1e-9) << at << ": 'symmetry_axis' is zero; give the axis direction, e.g. [0, 0, 1]";
      keys.axis = p;
      keys.axis_at = at;
    } else {
      keys.offset = p;
      keys.offset_at = at;
    }
    return;
  }
  VKL_CHECK(value.IsSequence() && value.size() > 0)
      << at << ": 'symmetry_transforms' must be a list of 4x4 transforms, each 16 numbers row-major (metres)";
  keys.transforms.emplace();
  keys.transforms_at = at;
  for (size_t i = 0; i < value.size(); ++i) {
    const std::string entry = "'symmetry_transforms' entry " + std::to_string(i + 1);
    const std::vector<double> v = numberList(value[i], 16, at, entry + " (4x4 row-major, metres)");
    const Eigen::Matrix4d M = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    // The same tolerance objects.yaml applies to poses: printed matrices are rounded.
    constexpr double kTol = 1e-4;
    VKL_CHECK((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < kTol &&
              std::abs(R.determinant() - 1) < kTol)
        << at << ": " << entry << " is not a rotation (its 3x3 part must be orthonormal with determinant +1)";
    VKL_CHECK(M.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), kTol))
        << at << ": " << entry << ": the last row must be 0 0 0 1";
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = M.topRightCorner<3, 1>();
    keys.transforms->push_back(T);
  }
}

// Puts the keys into the object after checking they fit its `symmetry`.
void applySymmetryKeys(ObjectClass& obj, const SymmetryKeys& keys) {
  if (obj.symmetry != Symmetry::Continuous) {
    VKL_CHECK(!keys.axis) << keys.axis_at << ": 'symmetry_axis' needs 'symmetry: continuous'";
    VKL_CHECK(!keys.offset) << keys.offset_at << ": 'symmetry_offset' needs 'symmetry: continuous'";
  }
  VKL_CHECK(!keys.transforms || obj.symmetry != Symmetry::None)
      << keys.transforms_at << ": 'symmetry_transforms' needs 'symmetry: discrete' (or continuous)";
  obj.symmetries = {};
  if (keys.transforms) obj.symmetries.discrete = *keys.transforms;
  obj.symmetry_offset_at_bounds_centre = false;
  if (obj.symmetry == Symmetry::Continuous) {
    obj.symmetries.continuous.push_back({keys.axis.value_or(Eigen::Vector3d::UnitZ()),
                                         keys.offset.value_or(Eigen::Vector3d::Zero())});
    obj.symmetry_offset_at_bounds_centre = !keys.offset;
  }
}

// An object added in code with only `symmetry` set gets the file's defaults (z axis through the
// bounding box centre); symmetry data on an object declared without symmetry is refused.
void completeSymmetries(ObjectClass& o, const std::string& where) {
  VKL_CHECK(o.symmetry != Symmetry::None || o.symmetries.empty())
      << where << ": symmetry transforms given, but the symmetry is 'none'";
  VKL_CHECK(o.symmetry == Symmetry::Continuous || o.symmetries.continuous.empty())
      << where << ": a continuous symmetry axis given, but the symmetry is '" << symmetryName(o.symmetry) << "'";
  if (o.symmetry == Symmetry::Continuous && o.symmetries.continuous.empty()) {
    o.symmetries.continuous.push_back({});
    o.symmetry_offset_at_bounds_centre = true;
  }
}

// The data keys, only where they differ from the defaults; numbers round-trip exactly.
void saveSymmetryKeys(YAML::Emitter& out, const ObjectClass& o) {
  const auto list = [&out](const auto& values) {
    out << YAML::Flow << YAML::BeginSeq;
    for (double v : values) {
      char buf[32];
      const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;  // shortest text that reads back as v
      out << std::string(buf, end);
    }
    out << YAML::EndSeq;
  };
  if (!o.symmetries.continuous.empty()) {
    const ContinuousSymmetry& c = o.symmetries.continuous.front();
    if (c.axis != Eigen::Vector3d::UnitZ()) {
      out << YAML::Key << "symmetry_axis" << YAML::Value;
      list(std::vector<double>(c.axis.data(), c.axis.data() + 3));
    }
    if (!o.symmetry_offset_at_bounds_centre) {
      out << YAML::Key << "symmetry_offset" << YAML::Value;
      list(std::vector<double>(c.offset.data(), c.offset.data() + 3));
    }
  }
  if (!o.symmetries.discrete.empty()) {
    out << YAML::Key << "symmetry_transforms" << YAML::Value << YAML::BeginSeq;
    for (const Eigen::Isometry3d& T : o.symmetries.discrete) {
      std::vector<double> m;
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m.push_back(T.matrix()(r, c));
      list(m);
    }
    out << YAML::EndSeq;
  }
}

}  // namespace

ObjectSymmetries objectSymmetries(const ObjectClass& object, const Mesh& mesh) {
  ObjectSymmetries s = object.symmetries;
  if (object.symmetry_offset_at_bounds_centre) {
    const MeshBounds b = bounds(mesh);
    const Eigen::Vector3d centre = 0.5 * (b.min + b.max).cast<double>();
    for (ContinuousSymmetry& c : s.continuous) c.offset = centre;
  }
  return s;
}

ObjectLibrary ObjectLibrary::load(const std::string& path) {
  const YAML::Node root = io::loadYamlFile(path);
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
    SymmetryKeys symmetry_keys;
    for (const auto& field : kv.second) {
      const std::string key = field.first.Scalar();
      const std::string at = path + ":" + std::to_string(field.first.Mark().line + 1) + ": object '" + name + "'";
      if (SymmetryKeys::reads(key)) {
        readSymmetryKey(symmetry_keys, key, field.second, at);
        continue;
      }
      VKL_CHECK(field.second.IsScalar()) << at << ": '" << key << "' must be a single value";
      const std::string value = field.second.Scalar();
      if (key == "mesh") {
        VKL_CHECK(!value.empty()) << at << ": empty mesh path";
        obj.mesh_path = absoluteNormal(fs::path(value).is_absolute() ? fs::path(value) : dir / value);
        has_mesh = true;
      } else if (key == "label") {
        VKL_CHECK(io::parseNumber(value, obj.label)) << at << ": label '" << value << "' is not an integer";
        has_label = true;
      } else if (key == "scale") {
        double scale = 0;
        VKL_CHECK(io::parseNumber(value, scale) && scale > 0 && std::isfinite(scale))
            << at << ": scale '" << value << "' is not a positive number (mesh units to metres, e.g. 0.001 for mm)";
        obj.scale = scale;
      } else if (key == "class_name") {
        obj.class_name = value;
      } else if (key == "symmetry") {
        obj.symmetry = parseSymmetry(value, at);
      } else {
        VKL_FAIL() << at << ": unknown key '" << key
                   << "' (expected mesh, label, scale, class_name, symmetry, symmetry_axis, symmetry_offset, "
                      "symmetry_transforms)";
      }
    }
    applySymmetryKeys(obj, symmetry_keys);
    VKL_CHECK(has_mesh) << where << ": missing 'mesh'";
    VKL_CHECK(has_label) << where << ": missing 'label'";
    lib.add(std::move(obj), where);
  }
  return lib;
}

ObjectLibrary ObjectLibrary::fromFolder(const std::string& dir, std::optional<double> scale) {
  std::error_code ec;
  VKL_CHECK(fs::is_directory(dir, ec)) << dir << ": no such folder";
  // name -> mesh: <name>/textured.obj (or google_16k/textured.obj), <name>/<one mesh file>, or a
  // loose <name>.<ext>. The map keeps them in sorted name order, which fixes the labels.
  std::map<std::string, fs::path> meshes;
  std::vector<fs::directory_entry> entries(fs::directory_iterator(dir), fs::directory_iterator{});
  for (const fs::directory_entry& e : entries) {
    const std::string file = e.path().filename().string();
    if (file.front() == '.') continue;
    fs::path mesh;
    std::string name = file;
    if (e.is_directory()) {
      mesh = findObjectMesh(e.path());
    } else if (isMeshFile(e.path())) {
      mesh = e.path();
      name = e.path().stem().string();
    } else {
      continue;
    }
    VKL_CHECK(!meshes.count(name)) << dir << ": object '" << name << "' has two meshes: '" << meshes[name].string()
                                   << "' and '" << mesh.string() << "'; keep one";
    meshes[name] = mesh;
  }
  VKL_CHECK(!meshes.empty()) << dir << ": no meshes (expected <name>/textured.obj, <name>/<mesh> or <name>.obj|ply|stl|vtp)";
  ObjectLibrary lib;
  lib.source_ = dir;
  for (const auto& [name, mesh] : meshes) {
    ObjectClass obj;
    obj.name = name;
    obj.mesh_path = absoluteNormal(mesh);
    obj.label = int(lib.size()) + 1;
    obj.scale = scale;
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
  completeSymmetries(object, where);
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
  out << YAML::Comment("vklabel object library: LabelFusion object_data.yaml + scale, class_name, symmetry");
  out << YAML::BeginMap;
  for (const ObjectClass& o : objects_) {
    // Relative paths keep the library valid when its folder moves with the meshes.
    const fs::path rel = fs::path(o.mesh_path).lexically_relative(dir);
    out << YAML::Key << o.name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "mesh" << YAML::Value << (rel.empty() ? o.mesh_path : rel.generic_string());
    out << YAML::Key << "label" << YAML::Value << o.label;
    if (o.scale) out << YAML::Key << "scale" << YAML::Value << *o.scale;
    if (o.class_name != o.name) out << YAML::Key << "class_name" << YAML::Value << o.class_name;
    if (o.symmetry != Symmetry::None) out << YAML::Key << "symmetry" << YAML::Value << symmetryName(o.symmetry);
    saveSymmetryKeys(out, o);
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  VKL_CHECK(out.good()) << path << ": cannot write the library: " << out.GetLastError();
  const std::string text = std::string(out.c_str()) + "\n";
  io::writeFileAtomic(path, text.data(), text.size());
}

std::string libraryFile(const std::string& file_or_folder) {
  std::error_code ec;
  return fs::is_directory(file_or_folder, ec) ? (fs::path(file_or_folder) / "object_data.yaml").string()
                                              : file_or_folder;
}

Mesh loadObjectMesh(const ObjectClass& object, std::vector<std::string>* warnings) {
  Mesh mesh = loadMesh(object.mesh_path, warnings);
  if (object.scale) {
    // A uniform positive scale keeps unit normals and the winding.
    for (Eigen::Vector3f& p : mesh.positions) p = (p.cast<double>() * *object.scale).cast<float>();
  } else {
    const Eigen::Vector3f extent = bounds(mesh).extent();
    VKL_CHECK(extent.maxCoeff() <= kMaxObjectExtent_m)
        << "object '" << object.name << "': mesh '" << object.mesh_path << "' is " << extent.x() << " x "
        << extent.y() << " x " << extent.z() << " m, too large for an object in metres; if the mesh is in "
        << "millimetres, give its library entry 'scale: 0.001' (or make the library with "
        << "'vklabel library init|add ... --scale 0.001')";
  }
  mesh.name = object.name;
  if (warnings)
    if (auto w = unitWarning(mesh)) warnings->push_back("object '" + object.name + "': " + *w);
  return mesh;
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

std::shared_ptr<const Mesh> MeshCache::get(const ObjectClass& object, std::vector<std::string>* warnings) {
  // The scale is part of the key: one file may serve entries in different units.
  std::ostringstream key;
  key << absoluteNormal(object.mesh_path) << (object.scale ? " scale " : "") << std::setprecision(17)
      << object.scale.value_or(0);
  std::lock_guard lock(mutex_);
  if (const auto it = meshes_.find(key.str()); it != meshes_.end()) return it->second;
  auto mesh = std::make_shared<const Mesh>(loadObjectMesh(object, warnings));
  meshes_.emplace(key.str(), mesh);
  return mesh;
}

size_t MeshCache::size() const {
  std::lock_guard lock(mutex_);
  return meshes_.size();
}

}  // namespace vklabel::mesh
