#include "core/scene/scene.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

#include "core/io/files.h"
#include "core/io/generation.h"
#include "core/io/yaml_file.h"
#include "core/types/error.h"

namespace vklabel::scene {

namespace fs = std::filesystem;

std::string Scene::path(const std::string& relative) const {
  if (relative.empty()) return {};
  fs::path p(relative);
  return (p.is_absolute() ? p : fs::path(folder) / p).lexically_normal().string();
}

std::string libraryPath(const Scene& s) {
  VKL_CHECK(!s.files.library.empty())
      << s.folder << "/scene.yaml: no 'library' (object_data.yaml) to take meshes and class ids from; set one with "
      << "'vklabel library use " << s.folder << " LIB', make one with 'vklabel library init LIB --meshes DIR --scene "
      << s.folder << "', or fuse with 'vklabel fuse LOG -o " << s.folder << " --library LIB'";
  return s.path(s.files.library);
}

namespace {

YAML::Node loadYaml(const std::string& path) {
  VKL_CHECK(fs::exists(path)) << path << ": file not found";
  return io::loadYamlFile(path);
}

// The file's own name is kept, not resolved: a scene file that is a link into the folder's
// generation (io/generation.h) is recorded by its name, not by the generation it points at now.
std::string relativeTo(const std::string& path, const std::string& folder) {
  if (path.empty()) return {};
  std::error_code ec;
  const fs::path p(path);
  if (!p.has_filename() || !p.has_parent_path()) {
    const fs::path rel = fs::relative(p, folder, ec);
    return ec || rel.empty() ? path : rel.string();
  }
  const fs::path dir = fs::relative(p.parent_path(), folder, ec);
  if (ec || dir.empty()) return path;
  return (dir == "." ? p.filename() : dir / p.filename()).string();
}

// The previous version stays beside the new one as FILE.bak: a save the user did not mean (a GUI
// session on the wrong scene) can be undone by hand.
void writeYamlAtomic(const std::string& path, const std::string& text) {
  std::error_code ec;
  if (fs::exists(path, ec)) {  // by rename too: the backup may be a link into a generation (io/generation.h)
    const std::vector<uint8_t> previous = io::readFileBytes(path);
    io::writeFileAtomic(path + ".bak", previous.data(), previous.size());
  }
  io::writeFileAtomic(path, text.data(), text.size());
}

// Keys a file of ours may hold: anything else is refused with its line rather than read past
// and then dropped by the next save.
void refuseUnknownKeys(const YAML::Node& map, const std::string& where, std::initializer_list<const char*> known) {
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (std::find_if(known.begin(), known.end(), [&](const char* k) { return key == k; }) != known.end()) continue;
    std::string list;
    for (const char* k : known) list += std::string(list.empty() ? "" : ", ") + k;
    VKL_FAIL() << where << ":" << kv.first.Mark().line + 1 << ": unknown key '" << key << "' (known: " << list
               << "); remove it or fix its spelling";
  }
}

}  // namespace

std::optional<std::string> rigidityProblem(const Eigen::Matrix4d& M, double tol) {
  if (!M.allFinite()) return "pose has NaN or infinite values";
  if (!M.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-9)) return "last row is not 0 0 0 1";
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > tol) {
    std::ostringstream os;
    os << "rotation is not orthonormal (|R^T R - I| = " << orth << ")";
    return os.str();
  }
  if (R.determinant() < 0) return "rotation is a reflection (det < 0)";
  return std::nullopt;
}

Scene loadScene(const std::string& folder) {
  Scene s;
  s.folder = fs::absolute(folder).lexically_normal().string();
  const std::string file = (fs::path(s.folder) / "scene.yaml").string();
  VKL_CHECK(fs::is_directory(s.folder)) << folder << ": not a scene folder (no such directory)";
  const YAML::Node y = loadYaml(file);
  VKL_CHECK(y.IsMap()) << file << ": expected a mapping of scene keys (docs/scene.md)";
  refuseUnknownKeys(y, file, {"log", "camera", "trajectory", "objects", "library", "mesh", "T_world_table"});
  auto str = [&](const char* key, std::string& out, bool required) {
    if (y[key]) {
      out = y[key].as<std::string>();
    } else {
      VKL_CHECK(!required) << file << ": missing key '" << key << "'";
    }
  };
  try {
    str("log", s.files.log, true);
    str("camera", s.files.camera, false);
    str("trajectory", s.files.trajectory, false);
    str("objects", s.files.objects, false);
    str("library", s.files.library, false);
    str("mesh", s.files.mesh, false);
    if (y["T_world_table"]) {
      const auto v = y["T_world_table"].as<std::vector<double>>();
      VKL_CHECK(v.size() == 16) << file << ": T_world_table needs 16 values (4x4 row-major), got " << v.size();
      Eigen::Matrix4d M = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
      if (auto why = rigidityProblem(M)) VKL_FAIL() << file << ": T_world_table: " << *why;
      s.T_world_table = Eigen::Isometry3d(M);
    }
  } catch (const YAML::Exception& e) {
    VKL_FAIL() << file << ":" << e.mark.line + 1 << ": " << e.msg;
  }
  return s;
}

namespace {

std::string sceneYamlText(const Scene& s) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Comment("vklabel scene (docs/scene.md); paths are relative to this folder");
  out << YAML::Key << "log" << YAML::Value << relativeTo(s.path(s.files.log), s.folder);
  if (!s.files.camera.empty()) out << YAML::Key << "camera" << YAML::Value << s.files.camera;
  out << YAML::Key << "trajectory" << YAML::Value << s.files.trajectory;
  out << YAML::Key << "objects" << YAML::Value << s.files.objects;
  if (!s.files.library.empty())
    out << YAML::Key << "library" << YAML::Value << relativeTo(s.path(s.files.library), s.folder);
  if (!s.files.mesh.empty()) out << YAML::Key << "mesh" << YAML::Value << relativeTo(s.path(s.files.mesh), s.folder);
  if (s.T_world_table) {
    const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> M = s.T_world_table->matrix();
    out << YAML::Key << "T_world_table" << YAML::Value << YAML::Flow
        << std::vector<double>(M.data(), M.data() + 16);
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

void saveScene(const Scene& s) {
  fs::create_directories(s.folder);
  writeYamlAtomic((fs::path(s.folder) / "scene.yaml").string(), sceneYamlText(s));
}

void saveScene(const Scene& s, io::Generation& generation) {
  const std::string current = (fs::path(s.folder) / "scene.yaml").string();
  std::error_code ec;
  if (fs::exists(current, ec)) {
    const std::vector<uint8_t> previous = io::readFileBytes(current);
    io::writeFileAtomic(generation.path("scene.yaml.bak"), previous.data(), previous.size());
  }
  const std::string text = sceneYamlText(s);
  io::writeFileAtomic(generation.path("scene.yaml"), text.data(), text.size());
}

std::vector<ObjectInstance> loadObjects(const std::string& path) {
  std::vector<ObjectInstance> objects;
  if (!fs::exists(path)) return objects;  // no alignment yet
  const YAML::Node y = loadYaml(path);
  const fs::path dir = fs::path(path).parent_path();
  if (y.IsNull()) return objects;  // an empty file
  // A file of objects without the top-level key was read as "no objects", and the next save
  // replaced it with an empty list.
  VKL_CHECK(y.IsMap() && y["objects"])
      << path << ": expected a top-level 'objects:' list (docs/scene.md); the file has "
      << (y.IsMap() ? "none" : "no mapping at its top");
  refuseUnknownKeys(y, path, {"objects"});
  const YAML::Node list = y["objects"];
  VKL_CHECK(list.IsSequence() || list.IsNull()) << path << ": 'objects' must be a list";
  std::set<int> instance_ids;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string where = path + ": object " + std::to_string(i + 1);
    try {
      ObjectInstance o;
      VKL_CHECK(n.IsMap()) << where << ": expected a mapping (object, mesh, class_id, instance_id, T_world_object)";
      refuseUnknownKeys(n, path, {"object", "mesh", "class_id", "instance_id", "T_world_object", "fit"});
      VKL_CHECK(n["object"] && n["mesh"] && n["class_id"] && n["instance_id"] && n["T_world_object"])
          << where << ": needs object, mesh, class_id, instance_id and T_world_object";
      o.object = n["object"].as<std::string>();
      const fs::path mesh = n["mesh"].as<std::string>();
      o.mesh_path = (mesh.is_absolute() ? mesh : dir / mesh).lexically_normal().string();
      o.class_id = n["class_id"].as<int>();
      o.instance_id = n["instance_id"].as<int>();
      VKL_CHECK(o.class_id >= 1 && o.class_id <= 65535)
          << where << " ('" << o.object << "'): class_id " << o.class_id << " outside 1..65535";
      VKL_CHECK(o.instance_id >= 1 && o.instance_id <= 65535)
          << where << " ('" << o.object << "'): instance_id " << o.instance_id
          << " outside 1..65535";
      VKL_CHECK(instance_ids.insert(o.instance_id).second)
          << where << " ('" << o.object << "'): duplicate instance_id " << o.instance_id;
      const auto v = n["T_world_object"].as<std::vector<double>>();
      VKL_CHECK(v.size() == 16) << where << ": T_world_object needs 16 values (4x4 row-major), got " << v.size();
      const Eigen::Matrix4d M = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
      if (auto why = rigidityProblem(M)) VKL_FAIL() << where << " ('" << o.object << "'): " << *why;
      o.T_world_object = Eigen::Isometry3d(M);
      if (const YAML::Node f = n["fit"]) {
        refuseUnknownKeys(f, path, {"method", "rmse_m", "inlier_fraction", "overlap", "passed"});
        FitStats fit;
        fit.rmse_m = f["rmse_m"].as<double>(0.0);
        fit.inlier_fraction = f["inlier_fraction"].as<double>(0.0);
        fit.overlap = f["overlap"].as<double>(0.0);
        fit.passed = f["passed"].as<bool>(false);
        fit.method = f["method"].as<std::string>("");
        o.fit = fit;
      }
      objects.push_back(std::move(o));
    } catch (const YAML::Exception& e) {
      VKL_FAIL() << where << " (line " << e.mark.line + 1 << "): " << e.msg;
    }
  }
  return objects;
}

void saveObjects(const std::string& path, const std::vector<ObjectInstance>& objects) {
  const std::string dir = fs::path(path).parent_path().string();
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Comment("vklabel objects (docs/scene.md): T_world_object is 4x4 row-major, metres");
  out << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  for (const auto& o : objects) {
    out << YAML::BeginMap;
    out << YAML::Key << "object" << YAML::Value << o.object;
    out << YAML::Key << "mesh" << YAML::Value << relativeTo(o.mesh_path, dir);
    out << YAML::Key << "class_id" << YAML::Value << o.class_id;
    out << YAML::Key << "instance_id" << YAML::Value << o.instance_id;
    const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> M = o.T_world_object.matrix();
    out << YAML::Key << "T_world_object" << YAML::Value << YAML::Flow << std::vector<double>(M.data(), M.data() + 16);
    if (o.fit) {
      out << YAML::Key << "fit" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "method" << YAML::Value << o.fit->method;
      out << YAML::Key << "rmse_m" << YAML::Value << o.fit->rmse_m;
      out << YAML::Key << "inlier_fraction" << YAML::Value << o.fit->inlier_fraction;
      out << YAML::Key << "overlap" << YAML::Value << o.fit->overlap;
      out << YAML::Key << "passed" << YAML::Value << o.fit->passed;
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  writeYamlAtomic(path, std::string(out.c_str()) + "\n");
}

}  // namespace vklabel::scene
