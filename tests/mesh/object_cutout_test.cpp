// The object cut-out on shapes standing on a table: what is kept, the closed bottom, the frame,
// simplification, and the errors.
#include <gtest/gtest.h>

#include "core/mesh/detail/polygon_fill.h"
#include "core/mesh/geometry.h"
#include "core/mesh/object_cutout.h"
#include "core/synth/synth.h"
#include "core/types/error.h"
#include "tests/mesh/cutout_test_util.h"

namespace vklabel {
namespace {

// A tilted, shifted table, so the table frame is not the world frame.
Eigen::Isometry3d tableInWorld() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.4, -0.2, 0.8);
  return T;
}

Eigen::Isometry3d at(double x, double y, double z = 0) { return Eigen::Isometry3d(Eigen::Translation3d(x, y, z)); }

// A box 0.1 x 0.06 x 0.12 m at (0.05, 0.02) and a cylinder beside it, on a 0.6 m table.
struct BoxScene {
  Eigen::Isometry3d T_world_table = tableInWorld();
  Eigen::Vector3f box_size{0.1f, 0.06f, 0.12f};
  Eigen::Vector3d box_centre_table{0.05, 0.02, 0.0};  // bottom centre
  Mesh mesh;
  BoxScene() {
    Mesh box = synth::makeBox(box_size);
    box.colors.assign(box.positions.size(), Eigen::Vector3f(0.1f, 0.6f, 0.2f));
    test::appendMesh(mesh, test::tableGrid(0.3f, 30), T_world_table);
    test::appendMesh(mesh, box, T_world_table * at(box_centre_table.x(), box_centre_table.y(), box_size.z() / 2));
    test::appendMesh(mesh, test::cylinder(0.03f, 0.08f), T_world_table * at(0.05, 0.13));
  }
};

TEST(ObjectCutout, TestShapesAreClosed) {
  EXPECT_TRUE(mesh::isClosedAndOutward(synth::makeBox({0.1f, 0.06f, 0.12f})));
  EXPECT_TRUE(mesh::isClosedAndOutward(test::cylinder(0.03f, 0.08f)));
  EXPECT_TRUE(mesh::isClosedAndOutward(test::revolve({{0.03f, 0}, {0.04f, 0}, {0.04f, 0.08f}, {0.03f, 0.08f}}, 40, true)));
}

TEST(ObjectCutout, BoxOnTableKeepsTheBoxClosedWithItsFrameAtTheBottomCentre) {
  const BoxScene s;
  mesh::CutoutCrop crop;
  // A click on the box top; the radius reaches into the cylinder, which must not be kept.
  crop.click_world = s.T_world_table * Eigen::Vector3d(0.06, 0.03, 0.12);
  crop.radius_m = 0.12;
  const mesh::ObjectCutout cut = mesh::cutOutObject(s.mesh, s.T_world_table, crop);
  EXPECT_TRUE(cut.warnings.empty()) << cut.warnings.front();
  EXPECT_GE(cut.dropped_parts, 1u);  // the piece of the cylinder inside the radius
  EXPECT_EQ(cut.bottom_loops, 1u);
  const MeshBounds b = mesh::bounds(cut.mesh);
  EXPECT_TRUE(b.extent().isApprox(s.box_size, 1e-5f)) << b.extent().transpose();
  EXPECT_NEAR(b.min.z(), 0.0f, 1e-6f);
  EXPECT_LT((0.5f * (b.min + b.max)).head<2>().norm(), 1e-6f);
  EXPECT_TRUE(mesh::isClosedAndOutward(cut.mesh));
  EXPECT_EQ(test::openEdgesBelow(cut.mesh, 0.001f), 0u);
  // The frame: origin at the box's bottom centre, z along the table normal.
  const Eigen::Isometry3d T_table_object = s.T_world_table.inverse() * cut.T_world_object;
  EXPECT_LT((T_table_object.translation() - s.box_centre_table).norm(), 1e-6);
  EXPECT_TRUE(T_table_object.linear().isIdentity(1e-9));
  ASSERT_EQ(cut.mesh.colors.size(), cut.mesh.positions.size());
  for (const Eigen::Vector3f& c : cut.mesh.colors) EXPECT_TRUE(c.isApprox(Eigen::Vector3f(0.1f, 0.6f, 0.2f), 1e-5f));
  ASSERT_EQ(cut.mesh.normals.size(), cut.mesh.positions.size());
}

TEST(ObjectCutout, BoxCropInTableCoordinates) {
  const BoxScene s;
  mesh::CutoutCrop crop;
  crop.box_table = Eigen::AlignedBox3d(Eigen::Vector3d(-0.02, -0.03, -0.01), Eigen::Vector3d(0.11, 0.06, 0.3));
  const mesh::ObjectCutout cut = mesh::cutOutObject(s.mesh, s.T_world_table, crop);
  EXPECT_EQ(cut.dropped_parts, 0u);  // the cylinder is outside the box
  EXPECT_TRUE(mesh::bounds(cut.mesh).extent().isApprox(s.box_size, 1e-5f));
  EXPECT_TRUE(mesh::isClosedAndOutward(cut.mesh));
}

TEST(ObjectCutout, RingFootGetsAnAnnularBottom) {
  // A tube on the table: its cut has an outer rim and a hole; the cap must be the ring between.
  const Eigen::Isometry3d T_world_table = tableInWorld();
  Mesh scene;
  test::appendMesh(scene, test::tableGrid(0.2f, 10), T_world_table);
  const Mesh tube = test::revolve({{0.03f, 0}, {0.04f, 0}, {0.04f, 0.08f}, {0.03f, 0.08f}}, 40, true);
  test::appendMesh(scene, tube, T_world_table * at(-0.05, 0.0));
  mesh::CutoutCrop crop;
  crop.click_world = T_world_table * Eigen::Vector3d(-0.05, 0.04, 0.05);
  crop.radius_m = 0.1;
  const mesh::ObjectCutout cut = mesh::cutOutObject(scene, T_world_table, crop);
  EXPECT_EQ(cut.bottom_loops, 2u);
  EXPECT_TRUE(mesh::isClosedAndOutward(cut.mesh));
  // The cap is the annulus: the area comes back, not a disc over the hole.
  EXPECT_NEAR(mesh::surfaceArea(cut.mesh), mesh::surfaceArea(tube), 1e-3 * mesh::surfaceArea(tube));
}

TEST(ObjectCutout, SimplifiesToTheTargetAndStaysClose) {
  const Eigen::Isometry3d T_world_table = tableInWorld();
  Mesh scene;
  test::appendMesh(scene, test::tableGrid(0.2f, 10), T_world_table);
  const Mesh ball = synth::makeSphere(0.05f, 64, 128);  // ~16k triangles
  test::appendMesh(scene, ball, T_world_table * at(0, 0, 0.05));
  mesh::CutoutCrop crop;
  crop.click_world = T_world_table * Eigen::Vector3d(0, 0, 0.1);
  mesh::CutoutOptions options;
  options.simplify.reset();
  const mesh::ObjectCutout full = mesh::cutOutObject(scene, T_world_table, crop, options);
  options.simplify = mesh::SimplifyOptions{.target_triangles = 2000, .max_error_m = 0.001};
  const mesh::ObjectCutout small = mesh::cutOutObject(scene, T_world_table, crop, options);
  EXPECT_GT(full.mesh.triangles.size(), 10000u);
  EXPECT_EQ(small.triangles_before_simplify, full.mesh.triangles.size());
  EXPECT_LE(small.mesh.triangles.size(), 2000u);
  EXPECT_GT(small.mesh.triangles.size(), 1000u);
  EXPECT_LE(small.simplify_error_m, 0.001);
  EXPECT_TRUE(mesh::isClosedAndOutward(small.mesh));
  EXPECT_EQ(small.mesh.colors.size(), small.mesh.positions.size());
  EXPECT_LT(test::meanDistance(small.mesh, full.mesh, 0.002), 0.0005);
  EXPECT_LT(test::meanDistance(full.mesh, small.mesh, 0.002), 0.0005);
}

TEST(ObjectCutout, ErrorsNameTheCrop) {
  const BoxScene s;
  mesh::CutoutCrop crop;
  crop.click_world = s.T_world_table * Eigen::Vector3d(0.25, -0.25, 0.0);  // bare table
  crop.radius_m = 0.02;
  try {
    mesh::cutOutObject(s.mesh, s.T_world_table, crop);
    FAIL() << "an empty crop must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("radius 0.02 m: no surface"), std::string::npos) << e.what();
  }
  EXPECT_THROW(mesh::cutOutObject(s.mesh, s.T_world_table, mesh::CutoutCrop{}), Error);  // neither click nor box
}

TEST(ObjectCutout, FloatingObjectKeepsItsBottomAndWarns) {
  const BoxScene s;
  Mesh scene = s.mesh;
  test::appendMesh(scene, synth::makeBox({0.05f, 0.05f, 0.05f}), s.T_world_table * at(-0.2, -0.2, 0.3));
  mesh::CutoutCrop crop;
  crop.click_world = s.T_world_table * Eigen::Vector3d(-0.2, -0.2, 0.3);
  crop.radius_m = 0.05;
  const mesh::ObjectCutout cut = mesh::cutOutObject(scene, s.T_world_table, crop);
  ASSERT_EQ(cut.warnings.size(), 1u);
  EXPECT_NE(cut.warnings[0].find("does not reach the table"), std::string::npos);
  EXPECT_TRUE(mesh::isClosedAndOutward(cut.mesh));
}

TEST(PolygonFill, ConcaveOutlineWithHole) {
  // An L-shape with a square hole in its long arm: area comes out right, triangles CCW.
  const std::vector<Eigen::Vector2d> p = {{0, 0}, {4, 0}, {4, 1}, {1, 1}, {1, 3}, {0, 3},
                                          {2.5, 0.25}, {2.5, 0.75}, {3, 0.75}, {3, 0.25}};
  const auto tris = mesh::detail::fillPolygons(p, {{0, 1, 2, 3, 4, 5}, {6, 7, 8, 9}});
  double area = 0;
  for (const auto& t : tris) {
    const double a2 = (p[t[1]] - p[t[0]]).x() * (p[t[2]] - p[t[0]]).y() - (p[t[1]] - p[t[0]]).y() * (p[t[2]] - p[t[0]]).x();
    EXPECT_GE(a2, 0.0);
    area += 0.5 * a2;
  }
  EXPECT_NEAR(area, 4 + 2 - 0.25, 1e-12);
  EXPECT_EQ(tris.size(), 6u - 2 + 4 + 2);  // n - 2 + 2 per hole
}

}  // namespace
}  // namespace vklabel
