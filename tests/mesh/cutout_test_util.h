#pragma once
// Shapes on a table for the object cut-out tests, and the measures they are checked with.
#include <Eigen/Geometry>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "core/align/point_index.h"
#include "core/mesh/detail/helpers.h"
#include "core/mesh/geometry.h"
#include "core/mesh/sampling.h"
#include "core/types/mesh.h"

namespace vklabel::test {

// A closed surface of revolution about z, outward counter-clockwise triangles: `profile` (r, z)
// runs counter-clockwise in the (r, z) half-plane; points with r = 0 are poles. closed_loop joins
// the last point to the first (a ring), else both ends must be poles.
inline Mesh revolve(const std::vector<Eigen::Vector2f>& profile, int segments, bool closed_loop) {
  Mesh m;
  std::vector<std::vector<int>> rings;
  for (const Eigen::Vector2f& p : profile) {
    std::vector<int> ring;
    for (int j = 0; j < segments; ++j) {
      if (p.x() == 0 && j > 0) {
        ring.push_back(ring.front());
        continue;
      }
      const double a = 2 * M_PI * j / segments;
      ring.push_back(int(m.positions.size()));
      m.positions.emplace_back(float(p.x() * std::cos(a)), float(p.x() * std::sin(a)), p.y());
    }
    rings.push_back(ring);
  }
  const size_t n = closed_loop ? rings.size() : rings.size() - 1;
  for (size_t i = 0; i < n; ++i) {
    const std::vector<int>&a = rings[i], &b = rings[(i + 1) % rings.size()];
    for (int j = 0; j < segments; ++j) {
      const int j1 = (j + 1) % segments;
      if (a[j] != a[j1]) m.triangles.emplace_back(a[j], a[j1], b[j1]);
      if (b[j1] != b[j]) m.triangles.emplace_back(a[j], b[j1], b[j]);
    }
  }
  m.colors.assign(m.positions.size(), Eigen::Vector3f(0.8f, 0.2f, 0.1f));
  mesh::computeVertexNormals(m);
  return m;
}

inline Mesh cylinder(float radius, float height, int segments = 48) {
  return revolve({{0, 0}, {radius, 0}, {radius, height}, {0, height}}, segments, false);
}

// The table top: a grid on z = 0, facing up, centred at the origin.
inline Mesh tableGrid(float half_size_m, int cells) {
  Mesh m;
  for (int y = 0; y <= cells; ++y)
    for (int x = 0; x <= cells; ++x)
      m.positions.emplace_back(half_size_m * (2.0f * x / cells - 1), half_size_m * (2.0f * y / cells - 1), 0.0f);
  const auto at = [&](int x, int y) { return y * (cells + 1) + x; };
  for (int y = 0; y < cells; ++y)
    for (int x = 0; x < cells; ++x) {
      m.triangles.emplace_back(at(x, y), at(x + 1, y), at(x + 1, y + 1));
      m.triangles.emplace_back(at(x, y), at(x + 1, y + 1), at(x, y + 1));
    }
  m.colors.assign(m.positions.size(), Eigen::Vector3f(0.4f, 0.4f, 0.4f));
  mesh::computeVertexNormals(m);
  return m;
}

// Appends `m` moved by T, with its colours as vertex colours (texture sampled at the UVs).
inline void appendMesh(Mesh& into, const Mesh& m, const Eigen::Isometry3d& T) {
  const int base = int(into.positions.size());
  for (size_t i = 0; i < m.positions.size(); ++i) {
    into.positions.push_back((T * m.positions[i].cast<double>()).cast<float>());
    into.colors.push_back(mesh::detail::vertexColor(m, i));
  }
  for (const Eigen::Vector3i& t : m.triangles) into.triangles.push_back(t + Eigen::Vector3i::Constant(base));
}

inline Mesh transformed(const Mesh& m, const Eigen::Isometry3d& T) {
  Mesh out;
  appendMesh(out, m, T);
  return out;
}

// Mean distance from samples of `a` (spacing_m apart) to the surface of `b`, measured to samples of
// `b` four times denser, which biases it by about spacing_m / 10. Samples of `a` below min_z are
// not counted.
inline double meanDistance(const Mesh& a, const Mesh& b, double spacing_m, float min_z = -1e30f) {
  std::vector<Eigen::Vector3f> pb;
  for (const SurfacePoint& s : mesh::sampleSurface(b, spacing_m / 4, 2)) pb.push_back(s.position);
  const align::PointIndex index(std::move(pb));
  double sum = 0;
  size_t count = 0;
  for (const SurfacePoint& s : mesh::sampleSurface(a, spacing_m, 1)) {
    if (s.position.z() < min_z) continue;
    float d2 = 0;
    index.nearest(s.position, 1.0f, &d2);
    sum += std::sqrt(double(d2));
    ++count;
  }
  return sum / double(count);
}

// Edges used by one triangle only (positions welded bitwise) whose ends are both at z <= z_max:
// holes left where the table was.
inline size_t openEdgesBelow(const Mesh& m, float z_max) {
  std::unordered_map<mesh::detail::PositionKey, int, mesh::detail::PositionKeyHash> weld;
  std::vector<int> id;
  for (const Eigen::Vector3f& p : m.positions) id.push_back(weld.try_emplace(mesh::detail::PositionKey(p), int(weld.size())).first->second);
  std::unordered_map<uint64_t, int> count;
  const auto key = [](int a, int b) { return uint64_t(uint32_t(std::min(a, b))) << 32 | uint32_t(std::max(a, b)); };
  for (const Eigen::Vector3i& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++count[key(id[size_t(t[k])], id[size_t(t[(k + 1) % 3])])];
  size_t open = 0;
  for (const Eigen::Vector3i& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (count[key(id[size_t(a)], id[size_t(b)])] == 1 && m.positions[size_t(a)].z() <= z_max &&
          m.positions[size_t(b)].z() <= z_max)
        ++open;
    }
  return open;
}

}  // namespace vklabel::test
