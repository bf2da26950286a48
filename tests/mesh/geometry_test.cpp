// Bounds, area, diameter (against brute force), vertex normals and surface sampling.
#include <gtest/gtest.h>

#include <random>

#include "core/mesh/geometry.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/sampling.h"
#include "core/types/error.h"
#include "tests/mesh/mesh_test_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

Mesh boxMesh() {
  const test::Box box;
  Mesh m;
  m.name = "box";
  m.positions = box.v;
  m.triangles = box.quads_as_tris;
  mesh::computeVertexNormals(m);
  return m;
}

TEST(MeshGeometry, ClosedAndOutwardOnlyForAWatertightOutwardSurface) {
  Mesh box = boxMesh();
  EXPECT_TRUE(mesh::isClosedAndOutward(box));
  // Unwelded (every triangle with its own vertex copies, as an OBJ with UV seams): still closed.
  Mesh split = box;
  split.positions.clear();
  split.triangles.clear();
  for (const auto& t : box.triangles) {
    const int base = int(split.positions.size());
    for (int k = 0; k < 3; ++k) split.positions.push_back(box.positions[size_t(t[k])]);
    split.triangles.emplace_back(base, base + 1, base + 2);
  }
  EXPECT_TRUE(mesh::isClosedAndOutward(split));
  Mesh open = box;  // one face missing
  open.triangles.resize(10);
  EXPECT_FALSE(mesh::isClosedAndOutward(open));
  Mesh inside_out = box;
  for (auto& t : inside_out.triangles) std::swap(t[1], t[2]);
  EXPECT_FALSE(mesh::isClosedAndOutward(inside_out));
  Mesh flipped_one = box;  // inconsistent winding
  std::swap(flipped_one.triangles[3][1], flipped_one.triangles[3][2]);
  EXPECT_FALSE(mesh::isClosedAndOutward(flipped_one));
  Mesh doubled = box;  // a face twice: edges shared by four triangles
  doubled.triangles.push_back(box.triangles[0]);
  EXPECT_FALSE(mesh::isClosedAndOutward(doubled));
  EXPECT_FALSE(mesh::isClosedAndOutward(Mesh{}));
}

double bruteForceDiameter(const std::vector<Eigen::Vector3f>& p) {
  double best = 0;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size(); ++j) best = std::max(best, (p[i].cast<double>() - p[j].cast<double>()).squaredNorm());
  return std::sqrt(best);
}

const Mesh* ycbCrackerBox() {
  static const Mesh mesh = [] {
    const auto p = test::dataPath("ycb-models/003_cracker_box/textured.obj");
    return p.empty() ? Mesh{} : mesh::loadMesh(p.string());
  }();
  return mesh.empty() ? nullptr : &mesh;
}

TEST(MeshGeometry, BoxBoundsAreaDiameter) {
  const Mesh m = boxMesh();
  const MeshBounds b = mesh::bounds(m);
  EXPECT_EQ(b.min, Eigen::Vector3f::Zero());
  EXPECT_TRUE(b.max.isApprox(Eigen::Vector3f(0.1f, 0.2f, 0.3f)));
  EXPECT_NEAR(mesh::surfaceArea(m), test::Box().area(), 1e-7);
  EXPECT_NEAR(mesh::diameter(m), std::sqrt(0.14), 1e-7);
  EXPECT_EQ(mesh::diameter(Mesh{}), 0.0);
}

TEST(MeshGeometry, DiameterMatchesBruteForce) {
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  std::uniform_real_distribution<float> u(-1, 1);
  // A blob, a sphere shell (the hard case: many near-maximal pairs) and a flat disc.
  for (int shape = 0; shape < 3; ++shape) {
    Mesh m;
    for (int i = 0; i < 3000; ++i) {
      Eigen::Vector3f p(g(rng), g(rng), g(rng));
      if (shape == 1) p = p.normalized() * 0.1f;
      if (shape == 2) p = Eigen::Vector3f(u(rng), u(rng), 0.001f * u(rng)) * 0.2f;
      m.positions.push_back(p);
    }
    EXPECT_DOUBLE_EQ(mesh::diameter(m), bruteForceDiameter(m.positions)) << "shape " << shape;
  }
  if (const Mesh* ycb = ycbCrackerBox()) {
    EXPECT_DOUBLE_EQ(mesh::diameter(*ycb), bruteForceDiameter(ycb->positions));
  }
}

TEST(MeshGeometry, AreaWeightedNormalsShareSeams) {
  Mesh m = boxMesh();
  for (size_t i = 0; i < m.positions.size(); ++i) {
    EXPECT_NEAR(m.normals[i].norm(), 1.0f, 1e-6f);
    const Eigen::Vector3f outward = (m.positions[i] - Eigen::Vector3f(0.05f, 0.1f, 0.15f)).normalized();
    EXPECT_GT(m.normals[i].dot(outward), 0.3f);  // every corner normal points out of the box
  }
  // Split corner 7 as an unwelded OBJ does along a UV seam: one triangle uses a copy. Both
  // copies keep the normal of the welded corner.
  const Eigen::Vector3f welded = m.normals[7];
  m.positions.push_back(m.positions[7]);
  *std::find(m.triangles[2].data(), m.triangles[2].data() + 3, 7) = int(m.positions.size() - 1);
  mesh::computeVertexNormals(m);
  EXPECT_TRUE(m.normals.back().isApprox(welded));
  EXPECT_TRUE(m.normals[7].isApprox(welded));
}

TEST(MeshSampling, DensityOnSurfaceUnitNormalsDeterministic) {
  const Mesh m = boxMesh();
  const double spacing = 0.004;
  const auto pts = mesh::sampleSurface(m, spacing, 42);
  const double expected = test::Box().area() / (spacing * spacing);  // 13750
  EXPECT_NEAR(double(pts.size()), expected, double(m.triangles.size()));
  const float size[3] = {0.1f, 0.2f, 0.3f};
  for (const SurfacePoint& p : pts) {
    ASSERT_NEAR(p.normal.norm(), 1.0f, 1e-6f);
    // On the face its normal names: the coordinate along the normal is at that face's plane.
    int axis;
    p.normal.cwiseAbs().maxCoeff(&axis);
    ASSERT_NEAR(p.normal.cwiseAbs()[axis], 1.0f, 1e-6f);
    const float plane = p.normal[axis] > 0 ? size[axis] : 0.0f;
    ASSERT_NEAR(p.position[axis], plane, 1e-6f);
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(p.position[k], -1e-6f);
      ASSERT_LE(p.position[k], size[k] + 1e-6f);
    }
  }
  // Per face, the count follows the area (0.02 m^2 face has 1/3 of the 0.06 m^2 face's points).
  int on_z0 = 0, on_x0 = 0;
  for (const SurfacePoint& p : pts) on_z0 += p.normal.z() < -0.5f, on_x0 += p.normal.x() < -0.5f;
  EXPECT_NEAR(double(on_z0) / on_x0, 0.02 / 0.06, 0.02);

  const auto again = mesh::sampleSurface(m, spacing, 42);
  ASSERT_EQ(again.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) ASSERT_EQ(again[i].position, pts[i].position);
  const auto other = mesh::sampleSurface(m, spacing, 43);
  EXPECT_NE(other.front().position, pts.front().position);
}

TEST(MeshSampling, RealMeshDensity) {
  const Mesh* m = ycbCrackerBox();
  if (!m) GTEST_SKIP() << test::missingDataReason("ycb-models/003_cracker_box/textured.obj");
  const double area = mesh::surfaceArea(*m);
  EXPECT_NEAR(area, 2 * (0.072 * 0.164 + 0.164 * 0.213 + 0.072 * 0.213), 0.02);  // a box with rounded edges
  const auto pts = mesh::sampleSurface(*m, 0.002, 1);
  EXPECT_NEAR(double(pts.size()), area / (0.002 * 0.002), 0.01 * area / (0.002 * 0.002));
  const MeshBounds b = mesh::bounds(*m);
  for (const SurfacePoint& p : pts) {
    ASSERT_NEAR(p.normal.norm(), 1.0f, 1e-5f);
    ASSERT_TRUE((p.position.array() >= b.min.array() - 1e-6f).all() && (p.position.array() <= b.max.array() + 1e-6f).all());
  }
}

TEST(MeshSampling, RejectsBadSpacing) {
  const Mesh m = boxMesh();
  EXPECT_THROW(mesh::sampleSurface(m, 0.0, 1), Error);
  EXPECT_THROW(mesh::sampleSurface(m, 1e-6, 1), Error);  // 1.4e11 points: a unit mistake
}

}  // namespace
}  // namespace vklabel
