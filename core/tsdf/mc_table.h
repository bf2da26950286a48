#pragma once
// The marching cubes case table (Lorensen & Cline 1987), built rather than typed in: for each of
// the 256 sign patterns of a cube's corners, the isosurface's segments on each face are linked
// into loops and each loop becomes a triangle fan. An ambiguous face (positive corners on a
// diagonal) always separates its positive corners, and both cubes sharing a face decide alike
// from the face's corners alone, so the surface has no cracks (the classic table's holes) and
// every mesh edge joins two triangles wherever the volume is observed.
//
// Corner c of a cube sits at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1) voxels. Edge e runs
// along axis e / 4 from corner edgeStart(e) to edgeStart(e) + (1 << (e / 4)). A corner is
// inside (bit c of the case set) when its TSDF is negative. Triangles wind counter-clockwise
// seen from the positive (free-space) side, so their normals point out of the surface.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vklabel::tsdf {

struct McTable {
  // Most triangles one case makes (as in the classic table).
  static constexpr int kMaxTriangles = 5;
  static constexpr int kStride = 1 + 3 * kMaxTriangles;  // per case: count, then edge triples
  std::vector<int32_t> cases;  // 256 * kStride

  int triangles(int c) const { return cases[size_t(c) * kStride]; }
  int edge(int c, int triangle, int corner) const { return cases[size_t(c) * kStride + 1 + 3 * triangle + corner]; }
};

// The corner an edge starts at (its lower end).
int edgeStart(int edge);
// Built once, on first use.
const McTable& mcTable();

}  // namespace vklabel::tsdf
