#include "core/mesh/mesh_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/io/files.h"
#include "core/mesh/mesh_detail.h"
#include "core/types/error.h"

namespace vklabel::mesh {
namespace fs = std::filesystem;

namespace {

// Per-vertex normals: the file's, normalised, and area-weighted ones where the file has none (or a
// zero vector, as OBJ corners without vn get).
void finishNormals(Mesh& mesh) {
  mesh.normals.resize(mesh.positions.size(), Eigen::Vector3f::Zero());
  bool missing = false;
  for (Eigen::Vector3f& n : mesh.normals) {
    const float len = n.norm();
    if (len > 1e-12f && std::isfinite(len)) {
      n /= len;
    } else {
      n.setZero();
      missing = true;
    }
  }
  if (!missing) return;
  const std::vector<Eigen::Vector3f> computed = detail::areaWeightedNormals(mesh);
  for (size_t i = 0; i < mesh.normals.size(); ++i)
    if (mesh.normals[i].isZero()) mesh.normals[i] = computed[i];
}

Eigen::Vector3f vertexColor(const Mesh& mesh, size_t i) {
  if (!mesh.colors.empty()) return mesh.colors[i];
  if (mesh.texture.empty() || mesh.uvs.empty()) return mesh.diffuse;
  // Nearest texel, v up. UVs outside [0, 1] repeat as in renderers; 1 itself is the last texel.
  const Eigen::Vector2f uv = mesh.uvs[i];
  const auto wrap = [](float t) { return t < 0 || t > 1 ? t - std::floor(t) : t; };
  const int u = std::min(mesh.texture.width - 1, int(wrap(uv.x()) * float(mesh.texture.width)));
  const int v = std::min(mesh.texture.height - 1, int((1.0f - wrap(uv.y())) * float(mesh.texture.height)));
  const ImageRgb8& t = mesh.texture;
  return Eigen::Vector3f(t.at(u, v, 0), t.at(u, v, 1), t.at(u, v, 2)) / 255.0f;
}

template <typename T>
void put(std::vector<uint8_t>& out, T value) {  // little-endian host
  const auto* p = reinterpret_cast<const uint8_t*>(&value);
  out.insert(out.end(), p, p + sizeof value);
}

}  // namespace

Mesh loadMesh(const std::string& path, std::vector<std::string>* warnings) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  std::vector<std::string> local;
  std::vector<std::string>& w = warnings ? *warnings : local;
  Mesh mesh;
  if (ext == ".obj") mesh = detail::parseObj(path, w);
  else if (ext == ".ply") mesh = detail::parsePly(path);
  else if (ext == ".stl") mesh = detail::parseStl(path);
  else VKL_FAIL() << path << ": unsupported mesh format '" << ext << "' (expected .obj, .ply or .stl)";
  VKL_CHECK(!mesh.triangles.empty()) << path << ": mesh has no triangles";
  mesh.name = fs::path(path).stem().string();
  finishNormals(mesh);
  return mesh;
}

void writePly(const std::string& path, const Mesh& mesh, double scale) {
  const bool has_uv = !mesh.uvs.empty();
  std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment written by vklabel\n"
      "element vertex " + std::to_string(mesh.positions.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (has_uv) header += "property float texture_u\nproperty float texture_v\n";
  header += "element face " + std::to_string(mesh.triangles.size()) +
            "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<uint8_t> out(header.begin(), header.end());
  out.reserve(out.size() + mesh.positions.size() * 35 + mesh.triangles.size() * 13);
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Eigen::Vector3f p = (mesh.positions[i].cast<double>() * scale).cast<float>();
    const Eigen::Vector3f n = i < mesh.normals.size() ? mesh.normals[i] : Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k) put(out, p[k]);
    for (int k = 0; k < 3; ++k) put(out, n[k]);
    const Eigen::Vector3f c = vertexColor(mesh, i);
    for (int k = 0; k < 3; ++k) put(out, uint8_t(std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255.0f)));
    if (has_uv) put(out, mesh.uvs[i].x()), put(out, mesh.uvs[i].y());
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    put(out, uint8_t(3));
    for (int k = 0; k < 3; ++k) put(out, int32_t(t[k]));
  }
  io::writeFileAtomic(path, out.data(), out.size());
}

}  // namespace vklabel::mesh
