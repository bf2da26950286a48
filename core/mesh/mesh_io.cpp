#include "core/mesh/mesh_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/io/ply.h"
#include "core/mesh/detail/helpers.h"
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

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

}  // namespace

namespace detail {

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

Mesh parsePly(const std::string& path) {
  io::PlyData ply = io::readPly(path);
  Mesh mesh;
  mesh.positions = std::move(ply.positions);
  mesh.normals = std::move(ply.normals);
  mesh.colors = std::move(ply.colors);
  mesh.uvs = std::move(ply.uvs);
  mesh.triangles = std::move(ply.triangles);
  return mesh;
}

}  // namespace detail

Mesh loadMesh(const std::string& path, std::vector<std::string>* warnings) {
  const std::string ext = lowerExtension(path);
  std::vector<std::string> local;
  std::vector<std::string>& w = warnings ? *warnings : local;
  Mesh mesh;
  if (ext == ".obj") mesh = detail::parseObj(path, w);
  else if (ext == ".ply") mesh = detail::parsePly(path);
  else if (ext == ".stl") mesh = detail::parseStl(path);
  else if (ext == ".vtp") mesh = detail::parseVtp(path);
  else VKL_FAIL() << path << ": unsupported mesh format '" << ext << "' (expected .obj, .ply, .stl or .vtp)";
  VKL_CHECK(!mesh.triangles.empty()) << path << ": mesh has no triangles";
  mesh.name = fs::path(path).stem().string();
  finishNormals(mesh);
  return mesh;
}

void writePly(const std::string& path, const Mesh& mesh, double scale) {
  io::PlyData ply;
  const size_t n = mesh.positions.size();
  ply.positions.reserve(n);
  ply.normals.reserve(n);
  ply.colors.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    ply.positions.push_back((mesh.positions[i].cast<double>() * scale).cast<float>());
    ply.normals.push_back(i < mesh.normals.size() ? mesh.normals[i] : Eigen::Vector3f::Zero());
    ply.colors.push_back(detail::vertexColor(mesh, i));
  }
  ply.uvs = mesh.uvs;
  ply.triangles = mesh.triangles;
  io::writePly(path, ply, {.comment = "written by vklabel", .face_element = true});
}

void saveMesh(const std::string& path, const Mesh& mesh) {
  VKL_CHECK(!mesh.triangles.empty()) << path << ": refusing to write a mesh without triangles";
  const std::string ext = lowerExtension(path);
  if (ext == ".ply") writePly(path, mesh);
  else if (ext == ".obj") detail::writeObj(path, mesh);
  else VKL_FAIL() << path << ": cannot write meshes as '" << ext << "' (use .ply or .obj)";
}

}  // namespace vklabel::mesh
