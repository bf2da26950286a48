// The OBJ writer: OBJ + MTL (+ the texture as PNG), read back by parseObj, Open3D, MeshLab and
// Blender. Vertex colours use the `v x y z r g b` extension those readers understand.
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <string>

#include "core/io/files.h"
#include "core/io/image_io.h"
#include "core/mesh/detail/helpers.h"
#include "core/types/error.h"

namespace vklabel::mesh::detail {
namespace {

namespace fs = std::filesystem;

// Shortest text that reads back as the same float.
void number(std::string& out, float v) {
  char buf[32];
  out += ' ';
  out.append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

template <int N>
void vector(std::string& out, const char* key, const Eigen::Matrix<float, N, 1>& v) {
  out += key;
  for (int k = 0; k < N; ++k) number(out, v[k]);
}

}  // namespace

void writeObj(const std::string& path, const Mesh& mesh) {
  const size_t n = mesh.positions.size();
  VKL_CHECK(mesh.normals.empty() || mesh.normals.size() == n) << path << ": " << mesh.normals.size() << " normals for " << n << " vertices";
  VKL_CHECK(mesh.uvs.empty() || mesh.uvs.size() == n) << path << ": " << mesh.uvs.size() << " UVs for " << n << " vertices";
  VKL_CHECK(mesh.colors.empty() || mesh.colors.size() == n) << path << ": " << mesh.colors.size() << " colours for " << n << " vertices";
  const fs::path obj(path);
  // OBJ readers split `mtllib` at spaces, so the side files get a name without them.
  std::string stem = obj.stem().string();
  std::replace(stem.begin(), stem.end(), ' ', '_');
  const bool textured = !mesh.texture.empty() && !mesh.uvs.empty();
  const bool has_uvs = !mesh.uvs.empty(), has_normals = !mesh.normals.empty();

  std::string mtl = "# written by vklabel\nnewmtl " + stem + "\n";
  vector<3>(mtl, "Kd", mesh.diffuse);
  mtl += "\n";
  if (textured) {
    const std::vector<uint8_t> png = io::encodePngRgb8(mesh.texture);
    io::writeFileAtomic((obj.parent_path() / (stem + ".png")).string(), png.data(), png.size());
    mtl += "map_Kd " + stem + ".png\n";
  }
  io::writeFileAtomic((obj.parent_path() / (stem + ".mtl")).string(), mtl.data(), mtl.size());

  std::string text = "# written by vklabel: " + std::to_string(n) + " vertices, " +
                     std::to_string(mesh.triangles.size()) + " triangles, metres\nmtllib " + stem + ".mtl\nusemtl " +
                     stem + "\n";
  text.reserve(text.size() + n * 96 + mesh.triangles.size() * 40);
  for (size_t i = 0; i < n; ++i) {
    vector<3>(text, "v", mesh.positions[i]);
    if (!mesh.colors.empty())
      for (int k = 0; k < 3; ++k) number(text, mesh.colors[i][k]);
    text += '\n';
  }
  for (const Eigen::Vector2f& uv : mesh.uvs) vector<2>(text, "vt", uv), text += '\n';
  for (const Eigen::Vector3f& nrm : mesh.normals) vector<3>(text, "vn", nrm), text += '\n';
  for (const Eigen::Vector3i& t : mesh.triangles) {
    text += 'f';
    for (int k = 0; k < 3; ++k) {
      VKL_CHECK(t[k] >= 0 && size_t(t[k]) < n) << path << ": triangle index " << t[k] << " out of range (" << n << " vertices)";
      const std::string i = std::to_string(t[k] + 1);  // OBJ counts from 1
      text += ' ' + i;
      if (has_uvs || has_normals) text += '/' + (has_uvs ? i : std::string()) + (has_normals ? '/' + i : std::string());
    }
    text += '\n';
  }
  io::writeFileAtomic(path, text.data(), text.size());
}

}  // namespace vklabel::mesh::detail
