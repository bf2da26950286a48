#include "core/tsdf/mc_table.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <vector>

#include "core/types/error.h"

namespace vklabel::tsdf {

namespace {

Eigen::Vector3d cornerPosition(int c) { return {double(c & 1), double((c >> 1) & 1), double((c >> 2) & 1)}; }

int edgeBetween(int a, int b) {
  const int d = a ^ b;
  const int axis = d == 1 ? 0 : d == 2 ? 1 : 2;
  const int lo = a < b ? a : b;
  for (int k = 0; k < 4; ++k)
    if (edgeStart(axis * 4 + k) == lo) return axis * 4 + k;
  VKL_FAIL() << "marching cubes: corners " << a << " and " << b << " share no edge";
}

Eigen::Vector3d edgeMidpoint(int e) {
  const int s = edgeStart(e);
  return 0.5 * (cornerPosition(s) + cornerPosition(s + (1 << (e / 4))));
}

// The two cube faces edge e lies on, as bits (axis * 2 + side).
int facesOfEdge(int e) {
  const int axis = e / 4, start = edgeStart(e);
  int faces = 0;
  for (int a = 0; a < 3; ++a)
    if (a != axis) faces |= 1 << (a * 2 + ((start >> a) & 1));
  return faces;
}

// Whether the fan of `loop` from loop[start] has a triangle with all three vertices on one face.
bool fanTouchesAFace(const std::vector<int>& loop, size_t start) {
  const size_t n = loop.size();
  for (size_t k = 1; k + 1 < n; ++k)
    if (facesOfEdge(loop[start]) & facesOfEdge(loop[(start + k) % n]) & facesOfEdge(loop[(start + k + 1) % n]))
      return true;
  return false;
}

McTable build() {
  McTable t;
  t.cases.assign(256 * McTable::kStride, -1);
  for (int c = 0; c < 256; ++c) {
    auto inside = [c](int corner) { return (c >> corner) & 1; };
    std::map<int, int> next;  // directed segments: edge -> edge, positive region on the left seen from outside
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        int ring[4];  // the face's corners in cyclic order
        const int uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int i = 0; i < 4; ++i) ring[i] = (side << axis) | (uv[i][0] << u) | (uv[i][1] << v);
        std::vector<std::pair<int, int>> segments;
        std::vector<int> crossing;  // ring positions i whose edge (ring[i], ring[i+1]) crosses
        for (int i = 0; i < 4; ++i)
          if (inside(ring[i]) != inside(ring[(i + 1) % 4])) crossing.push_back(i);
        if (crossing.size() == 2) {
          segments.push_back({crossing[0], crossing[1]});
        } else if (crossing.size() == 4) {  // ambiguous: cut off each positive corner on its own
          for (int i = 0; i < 4; ++i)
            if (!inside(ring[i])) segments.push_back({(i + 3) % 4, i});
        }
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[axis] = side ? 1.0 : -1.0;
        for (auto [i, j] : segments) {
          int ea = edgeBetween(ring[i], ring[(i + 1) % 4]), eb = edgeBetween(ring[j], ring[(j + 1) % 4]);
          const Eigen::Vector3d A = edgeMidpoint(ea), B = edgeMidpoint(eb);
          const Eigen::Vector3d left = n.cross(B - A);
          const int c0 = edgeStart(ea), c1 = c0 + (1 << (ea / 4));
          const int left_corner = left.dot(cornerPosition(c0) - A) > 0 ? c0 : c1;
          if (inside(left_corner)) std::swap(ea, eb);
          VKL_CHECK(!next.count(ea)) << "marching cubes: case " << c << " leaves edge " << ea << " twice";
          next[ea] = eb;
        }
      }
    }
    int n_tri = 0;
    while (!next.empty()) {
      std::vector<int> loop{next.begin()->first};
      for (int e = next.at(loop[0]); e != loop[0]; e = next.at(e)) loop.push_back(e);
      for (int e : loop) next.erase(e);
      // The fan starts where none of its triangles lies in a cube face: a loop through an
      // ambiguous face has four vertices on it, and a flat triangle there is also made by the
      // neighbour cube sharing the face, which joins four triangles at one edge.
      size_t start = 0;
      while (start < loop.size() && fanTouchesAFace(loop, start)) ++start;
      VKL_CHECK(start < loop.size()) << "marching cubes: case " << c << " has no fan off the cube faces";
      std::rotate(loop.begin(), loop.begin() + std::ptrdiff_t(start), loop.end());
      for (size_t k = 1; k + 1 < loop.size(); ++k, ++n_tri) {
        VKL_CHECK(n_tri < McTable::kMaxTriangles) << "marching cubes: case " << c << " makes more than "
                                                  << McTable::kMaxTriangles << " triangles";
        int* tri = &t.cases[size_t(c) * McTable::kStride + 1 + 3 * size_t(n_tri)];
        tri[0] = loop[0], tri[1] = loop[k], tri[2] = loop[k + 1];
      }
    }
    t.cases[size_t(c) * McTable::kStride] = n_tri;
  }
  return t;
}

}  // namespace

int edgeStart(int edge) {
  const int axis = edge / 4, k = edge % 4;
  const int a = k & 1, b = k >> 1;  // the offsets along the two other axes, in axis order
  if (axis == 0) return (a << 1) | (b << 2);
  if (axis == 1) return a | (b << 2);
  return a | (b << 1);
}

const McTable& mcTable() {
  static const McTable table = build();
  return table;
}

}  // namespace vklabel::tsdf
