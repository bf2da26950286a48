#pragma once
// Small meshes written as files in each format, and a format-independent view of the geometry.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/types/mesh.h"

namespace vklabel::test {

inline void writeFile(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

template <typename T>
void append(std::string& out, T value, bool big_endian = false) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof b);
  if (big_endian) std::reverse(b, b + sizeof b);
  out.append(b, sizeof b);
}

// An axis-aligned box [0, 0.1] x [0, 0.2] x [0, 0.3] m, outward counter-clockwise triangles.
struct Box {
  static constexpr float kSize[3] = {0.1f, 0.2f, 0.3f};
  // Corner i has coordinate k at kSize[k] when bit k of i is set. Faces as quads, counter-clockwise
  // seen from outside: -z, +z, -y, +y, -x, +x; each splits into triangles (0 1 2), (0 2 3).
  static constexpr int kQuads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<Eigen::Vector3f> v;
  std::vector<Eigen::Vector3i> quads_as_tris;  // 12 triangles
  Box() {
    for (int i = 0; i < 8; ++i) v.emplace_back(i & 1 ? kSize[0] : 0, i & 2 ? kSize[1] : 0, i & 4 ? kSize[2] : 0);
    for (const auto& q : kQuads) {
      quads_as_tris.emplace_back(q[0], q[1], q[2]);
      quads_as_tris.emplace_back(q[0], q[2], q[3]);
    }
  }
  double area() const { return 2.0 * (0.1 * 0.2 + 0.2 * 0.3 + 0.1 * 0.3); }
};

// Triangles as position triples, each rotated to start at its smallest corner (winding kept) and
// sorted: equal for two meshes with the same surface, however their vertices are indexed.
inline std::vector<std::array<std::array<float, 3>, 3>> triangleSet(const Mesh& m) {
  std::vector<std::array<std::array<float, 3>, 3>> out;
  for (const Eigen::Vector3i& t : m.triangles) {
    std::array<std::array<float, 3>, 3> tri;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& p = m.positions[size_t(t[k])];
      tri[size_t(k)] = {p.x(), p.y(), p.z()};
    }
    std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
    out.push_back(tri);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace vklabel::test
