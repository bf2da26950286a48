#include "core/mesh/simplify.h"

#include <meshoptimizer.h>

#include <cstdint>

#include "core/mesh/geometry.h"
#include "core/types/error.h"

namespace vklabel::mesh {

SimplifyResult simplify(const Mesh& mesh, const SimplifyOptions& options) {
  VKL_CHECK(options.target_triangles >= 1) << "simplify: the target triangle count must be at least 1";
  SimplifyResult result{.mesh = mesh};
  if (mesh.triangles.size() <= options.target_triangles) return result;
  std::vector<unsigned> indices;
  indices.reserve(mesh.triangles.size() * 3);
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) indices.push_back(unsigned(t[k]));
  const float* xyz = mesh.positions.front().data();
  // meshoptimizer measures the error relative to the mesh extent.
  const float scale = meshopt_simplifyScale(xyz, mesh.positions.size(), sizeof(Eigen::Vector3f));
  std::vector<unsigned> kept(indices.size());
  float relative_error = 0;
  kept.resize(meshopt_simplify(kept.data(), indices.data(), indices.size(), xyz, mesh.positions.size(),
                               sizeof(Eigen::Vector3f), options.target_triangles * 3,
                               float(options.max_error_m / std::max(scale, 1e-12f)), 0, &relative_error));
  result.error_m = double(relative_error) * scale;

  // Compact: only the vertices the kept triangles use, in first-use order.
  Mesh& out = result.mesh;
  out.positions.clear(), out.normals.clear(), out.uvs.clear(), out.colors.clear(), out.triangles.clear();
  std::vector<int> remap(mesh.positions.size(), -1);
  for (unsigned& i : kept) {
    if (remap[i] < 0) {
      remap[i] = int(out.positions.size());
      out.positions.push_back(mesh.positions[i]);
      if (!mesh.uvs.empty()) out.uvs.push_back(mesh.uvs[i]);
      if (!mesh.colors.empty()) out.colors.push_back(mesh.colors[i]);
    }
    i = unsigned(remap[i]);
  }
  for (size_t k = 0; k + 2 < kept.size(); k += 3)
    out.triangles.emplace_back(int(kept[k]), int(kept[k + 1]), int(kept[k + 2]));
  computeVertexNormals(out);
  return result;
}

}  // namespace vklabel::mesh
