// The generated marching cubes table: each case's triangles use only the edges whose corners
// differ in sign, every such edge, and each edge of the case's surface joins two of its
// triangles or lies on a cube face (where the neighbour cube continues it).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <set>

#include "core/tsdf/mc_table.h"

using namespace vklabel::tsdf;

TEST(McTable, TrianglesUseExactlyTheCrossingEdges) {
  const McTable& t = mcTable();
  EXPECT_EQ(t.triangles(0), 0);
  EXPECT_EQ(t.triangles(255), 0);
  for (int c = 0; c < 256; ++c) {
    std::set<int> used, crossing;
    for (int e = 0; e < 12; ++e) {
      const int a = edgeStart(e), b = a + (1 << (e / 4));
      if (((c >> a) & 1) != ((c >> b) & 1)) crossing.insert(e);
    }
    for (int i = 0; i < t.triangles(c); ++i)
      for (int k = 0; k < 3; ++k) used.insert(t.edge(c, i, k));
    EXPECT_EQ(used, crossing) << "case " << c;
  }
}

TEST(McTable, OneInsideCornerIsCutOffFacingIt) {
  const McTable& t = mcTable();
  // Corner 0 outside (positive), the rest inside: one triangle whose normal points to corner 0.
  const int c = 0xfe;
  ASSERT_EQ(t.triangles(c), 1);
  auto mid = [](int e) {
    Eigen::Vector3d p(edgeStart(e) & 1, (edgeStart(e) >> 1) & 1, (edgeStart(e) >> 2) & 1);
    p[e / 4] += 0.5;
    return p;
  };
  const Eigen::Vector3d a = mid(t.edge(c, 0, 0)), b = mid(t.edge(c, 0, 1)), d = mid(t.edge(c, 0, 2));
  EXPECT_LT((b - a).cross(d - a).dot(Eigen::Vector3d::Ones()), 0.0) << "the normal points to free space";
}

// A triangle with its three vertices on one cube face would be made by the neighbour cube
// sharing that face too (same vertices), joining four triangles at an edge: no fan does that.
TEST(McTable, NoTriangleLiesInACubeFace) {
  const McTable& t = mcTable();
  auto faces = [](int e) {
    int f = 0;
    for (int a = 0; a < 3; ++a)
      if (a != e / 4) f |= 1 << (a * 2 + ((edgeStart(e) >> a) & 1));
    return f;
  };
  for (int c = 0; c < 256; ++c)
    for (int i = 0; i < t.triangles(c); ++i)
      EXPECT_EQ(faces(t.edge(c, i, 0)) & faces(t.edge(c, i, 1)) & faces(t.edge(c, i, 2)), 0)
          << "case " << c << " triangle " << i;
}
