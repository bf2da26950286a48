// Wavefront OBJ + MTL. The mesh is unwelded per unique (v, vt, vn) triple so every attribute is
// per vertex, as the renderer wants; polygons become triangle fans.
#include <filesystem>
#include <map>
#include <unordered_map>

#include "core/io/files.h"
#include "core/io/image_io.h"
#include "core/io/text_parse.h"
#include "core/mesh/detail/helpers.h"
#include "core/types/error.h"

namespace vklabel::mesh::detail {
namespace {

namespace fs = std::filesystem;

struct Material {
  Eigen::Vector3f kd = Mesh().diffuse;
  std::string texture;  // path resolved against the mtl folder; empty when none
  std::string mtl;      // the file that defined it, for warnings
};

// map_Kd [-option args...] file: options start with '-' and take on/off or number arguments;
// what remains is the file name (which may contain spaces).
std::string textureFileName(std::string_view args) {
  args = io::trim(args);
  while (!args.empty() && args.front() == '-') {
    std::string_view rest = args;
    io::nextToken(rest);  // the option
    for (;;) {
      std::string_view peek = rest;
      const std::string_view tok = io::nextToken(peek);
      double number;
      if (tok.empty() || !(tok == "on" || tok == "off" || io::parseNumber(tok, number))) break;
      rest = peek;
    }
    args = io::trim(rest);
  }
  std::string name(args);
  for (char& c : name)
    if (c == '\\') c = '/';  // files written on Windows
  return name;
}

void parseMtl(const std::string& mtl_path, std::map<std::string, Material>& materials,
              std::vector<std::string>& warnings) {
  std::error_code ec;
  if (!fs::exists(mtl_path, ec)) {
    warnings.push_back(mtl_path + ": material file not found; the mesh gets the default colour");
    return;
  }
  const std::string text = io::readTextFile(mtl_path);
  const fs::path dir = fs::path(mtl_path).parent_path();
  io::LineReader lines(text);
  std::string_view line;
  Material* current = nullptr;
  while (lines.next(line)) {
    std::string_view rest = line.substr(0, line.find('#'));
    const std::string_view key = io::nextToken(rest);
    if (key == "newmtl") {
      current = &materials[std::string(io::trim(rest))];
      *current = Material{};
      current->mtl = mtl_path;
      continue;
    }
    if (key != "Kd" && key != "map_Kd") continue;  // the only properties a label renderer needs
    VKL_CHECK(current) << mtl_path << ":" << lines.number() << ": '" << key << "' before any newmtl";
    if (key == "Kd") {
      for (int i = 0; i < 3; ++i) {
        const std::string_view tok = io::nextToken(rest);
        VKL_CHECK(io::parseNumber(tok, current->kd[i]))
            << mtl_path << ":" << lines.number() << ": expected 'Kd r g b', got '" << io::trim(line) << "'";
      }
    } else {
      const std::string name = textureFileName(rest);
      VKL_CHECK(!name.empty()) << mtl_path << ":" << lines.number() << ": map_Kd without a file name";
      current->texture = (dir / name).lexically_normal().string();
    }
  }
}

// A face corner "v", "v/vt", "v//vn" or "v/vt/vn"; 1-based, negative = relative to the end.
// Returns 0-based indices, -1 for absent vt/vn.
struct Corner {
  int v = -1, vt = -1, vn = -1;
  bool operator==(const Corner& o) const { return v == o.v && vt == o.vt && vn == o.vn; }
};
struct CornerHash {
  size_t operator()(const Corner& c) const {
    uint64_t h = uint32_t(c.v);
    h = h * 0x9E3779B97F4A7C15ull ^ uint32_t(c.vt);
    h = h * 0x9E3779B97F4A7C15ull ^ uint32_t(c.vn);
    return size_t(h ^ (h >> 29));
  }
};

class ObjParser {
 public:
  ObjParser(const std::string& path, std::vector<std::string>& warnings) : path_(path), warnings_(warnings) {}

  Mesh parse() {
    const std::string text = io::readTextFile(path_);
    io::LineReader lines(text);
    std::string_view line;
    while (lines.next(line)) {
      line_ = line;
      line_number_ = lines.number();
      std::string_view rest = line.substr(0, line.find('#'));
      const std::string_view key = io::nextToken(rest);
      if (key == "v") {
        positions_.push_back(readVector<3>(rest));
        // "v x y z w" (w ignored) or "v x y z r g b", the vertex-colour extension of MeshLab & co.
        int extra = 0;
        for (std::string_view peek = rest; !io::nextToken(peek).empty();) ++extra;
        if (extra == 3) {
          colors_.resize(positions_.size(), Eigen::Vector3f::Ones());
          colors_.back() = readVector<3>(rest);
        } else if (extra > 1) {
          fail("expected 'v x y z [w]' or 'v x y z r g b'");
        }
      } else if (key == "vt") {
        uvs_.push_back(readVector<2>(rest));  // an optional w is ignored
      } else if (key == "vn") {
        // Real scans carry "vn nan nan nan" (three YCB-Video meshes): such a normal counts as
        // missing, and loadMesh computes it from the triangles.
        const Eigen::Vector3f n = readVector<3>(rest, true);
        normals_.push_back(n.allFinite() ? n : Eigen::Vector3f::Zero());
      } else if (key == "f") {
        readFace(rest);
      } else if (key == "usemtl") {
        material_ = std::string(io::trim(rest));
      } else if (key == "mtllib") {
        // Several files may be listed; names with spaces are not supported by this keyword.
        const fs::path dir = fs::path(path_).parent_path();
        for (std::string_view name = io::nextToken(rest); !name.empty(); name = io::nextToken(rest))
          parseMtl((dir / name).lexically_normal().string(), materials_, warnings_);
      }
      // Everything else (o, g, s, l, p, free-form geometry) does not affect a triangle mesh.
    }
    Mesh mesh = std::move(mesh_);
    if (uvs_.empty()) mesh.uvs.clear();
    if (!colors_.empty()) {
      colors_.resize(positions_.size(), Eigen::Vector3f::Ones());
      mesh.colors.reserve(source_.size());
      for (int v : source_) mesh.colors.push_back(colors_[size_t(v)]);
    }
    applyMaterial(mesh);
    return mesh;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    VKL_FAIL() << path_ << ":" << line_number_ << ": " << what << " in '" << io::trim(line_) << "'";
  }

  template <int N>
  Eigen::Matrix<float, N, 1> readVector(std::string_view& rest, bool allow_nonfinite = false) const {
    Eigen::Matrix<float, N, 1> out;
    for (int i = 0; i < N; ++i) {
      const std::string_view tok = io::nextToken(rest);
      if (tok.empty()) fail("expected " + std::to_string(N) + " numbers");
      if (!io::parseNumber(tok, out[i], allow_nonfinite)) fail("bad number '" + std::string(tok) + "'");
    }
    return out;
  }

  int resolve(std::string_view tok, size_t count, const char* what) const {
    int i = 0;
    if (!io::parseNumber(tok, i) || i == 0) fail(std::string("bad ") + what + " index '" + std::string(tok) + "'");
    const long long resolved = i > 0 ? i - 1LL : static_cast<long long>(count) + i;
    if (resolved < 0 || resolved >= static_cast<long long>(count))
      fail(std::string(what) + " index " + std::to_string(i) + " out of range (" + std::to_string(count) +
           " defined before this line)");
    return int(resolved);
  }

  Corner readCorner(std::string_view tok) const {
    Corner c;
    const size_t s1 = tok.find('/');
    c.v = resolve(tok.substr(0, s1), positions_.size(), "vertex");
    if (s1 == std::string_view::npos) return c;
    const std::string_view rest = tok.substr(s1 + 1);
    const size_t s2 = rest.find('/');
    const std::string_view vt = rest.substr(0, s2);
    if (!vt.empty()) c.vt = resolve(vt, uvs_.size(), "texture coordinate");
    if (s2 != std::string_view::npos) c.vn = resolve(rest.substr(s2 + 1), normals_.size(), "normal");
    return c;
  }

  int vertexOf(const Corner& c) {
    const auto [it, inserted] = index_of_.try_emplace(c, int(mesh_.positions.size()));
    if (inserted) {
      mesh_.positions.push_back(positions_[size_t(c.v)]);
      // Attributes a corner lacks stay zero; loadMesh computes the missing normals.
      mesh_.uvs.push_back(c.vt >= 0 ? uvs_[size_t(c.vt)] : Eigen::Vector2f::Zero());
      mesh_.normals.push_back(c.vn >= 0 ? normals_[size_t(c.vn)] : Eigen::Vector3f::Zero());
      source_.push_back(c.v);
    }
    return it->second;
  }

  void readFace(std::string_view rest) {
    corners_.clear();
    for (std::string_view tok = io::nextToken(rest); !tok.empty(); tok = io::nextToken(rest))
      corners_.push_back(vertexOf(readCorner(tok)));
    if (corners_.size() < 3) fail("a face needs at least 3 vertices");
    for (size_t i = 1; i + 1 < corners_.size(); ++i)
      mesh_.triangles.emplace_back(corners_[0], corners_[i], corners_[i + 1]);
    triangles_per_material_[material_] += corners_.size() - 2;
  }

  // Faces before any usemtl take the only material of the file, as common viewers do.
  const Material* material(const std::string& name) const {
    if (name.empty() && materials_.size() == 1) return &materials_.begin()->second;
    const auto it = materials_.find(name);
    return it == materials_.end() ? nullptr : &it->second;
  }

  // A Mesh has one material: keep the one most triangles use (warn when others differ), load
  // its texture; a missing texture is a warning and the mesh keeps the diffuse colour.
  void applyMaterial(Mesh& mesh) const {
    const Material* chosen = nullptr;
    std::string chosen_name;
    size_t chosen_count = 0, total = 0;
    for (const auto& [name, count] : triangles_per_material_) {
      total += count;
      const Material* m = material(name);
      if (m && count > chosen_count) chosen = m, chosen_name = name, chosen_count = count;
    }
    if (!chosen) return;
    for (const auto& [name, count] : triangles_per_material_) {
      const Material* m = material(name);
      if (!m || (m->texture == chosen->texture && m->kd == chosen->kd)) continue;
      warnings_.push_back(path_ + ": uses several materials; only '" + chosen_name + "' (" +
                          std::to_string(chosen_count) + " of " + std::to_string(total) + " triangles) is kept");
      break;
    }
    mesh.diffuse = chosen->kd;
    if (chosen->texture.empty()) return;
    std::error_code ec;
    if (!fs::exists(chosen->texture, ec)) {
      warnings_.push_back(chosen->mtl + ": texture '" + chosen->texture + "' not found; using the diffuse colour");
      return;
    }
    try {
      mesh.texture = io::readColorImage(chosen->texture);
    } catch (const Error& e) {
      warnings_.push_back(chosen->mtl + ": texture unreadable (" + e.what() + "); using the diffuse colour");
    }
  }

  const std::string path_;
  std::vector<std::string>& warnings_;
  std::string_view line_;
  int line_number_ = 0;
  std::vector<Eigen::Vector3f> positions_, normals_, colors_;
  std::vector<Eigen::Vector2f> uvs_;
  std::vector<int> corners_;
  std::vector<int> source_;  // per output vertex: its 'v' index (for vertex colours)
  std::unordered_map<Corner, int, CornerHash> index_of_;
  std::map<std::string, Material> materials_;
  std::string material_;
  std::map<std::string, size_t> triangles_per_material_;
  Mesh mesh_;
};

}  // namespace

Mesh parseObj(const std::string& path, std::vector<std::string>& warnings) {
  return ObjParser(path, warnings).parse();
}

}  // namespace vklabel::mesh::detail
