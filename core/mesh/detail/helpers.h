#pragma once
// Private helpers of the mesh library: the format parsers and the OBJ writer, vertex colours and
// normals, position keys for welding.
#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/types/mesh.h"

namespace vklabel::mesh::detail {

// The format parsers behind loadMesh; they return raw meshes (normals may be missing or zero,
// triangles may be none), loadMesh finishes them.
Mesh parseObj(const std::string& path, std::vector<std::string>& warnings);
Mesh parsePly(const std::string& path);
Mesh parseStl(const std::string& path);
Mesh parseVtp(const std::string& path);
// OBJ + MTL named after the OBJ's stem (+ <stem>.png when the mesh has a texture and UVs), next to it.
void writeObj(const std::string& path, const Mesh& mesh);

// The colour of vertex i: its vertex colour, else the texture's nearest texel at its UV, else the
// diffuse colour (mesh_io.cpp; the PLY writer and the object cut-out).
Eigen::Vector3f vertexColor(const Mesh& mesh, size_t i);

// Area-weighted vertex normals (geometry.cpp), shared by computeVertexNormals and loadMesh.
std::vector<Eigen::Vector3f> areaWeightedNormals(const Mesh& mesh);

// Bitwise key of a position: welding and seam-sharing treat only identical floats as one point.
struct PositionKey {
  uint32_t bits[3];
  explicit PositionKey(const Eigen::Vector3f& p) {
    for (int i = 0; i < 3; ++i) {
      const float f = p[i] == 0.0f ? 0.0f : p[i];  // -0 and +0 are the same point
      std::memcpy(&bits[i], &f, 4);
    }
  }
  bool operator==(const PositionKey& o) const {
    return bits[0] == o.bits[0] && bits[1] == o.bits[1] && bits[2] == o.bits[2];
  }
};
struct PositionKeyHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = k.bits[0];
    h = h * 0x9E3779B97F4A7C15ull ^ k.bits[1];
    h = h * 0x9E3779B97F4A7C15ull ^ k.bits[2];
    return size_t(h ^ (h >> 29));
  }
};

}  // namespace vklabel::mesh::detail
