// saveMesh: PLY and OBJ (+ MTL, + texture) written and read back by our own loader.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/io/files.h"
#include "core/mesh/mesh_io.h"
#include "core/types/error.h"
#include "tests/mesh/mesh_test_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

// The test box with per-vertex colours, normals and UVs (each vertex its own values).
Mesh colouredBox() {
  const test::Box box;
  Mesh m;
  m.positions = box.v;
  m.triangles = box.quads_as_tris;
  for (size_t i = 0; i < m.positions.size(); ++i) {
    m.colors.emplace_back(float(i) / 7.0f, 1.0f - float(i) / 7.0f, 0.25f);
    m.normals.push_back((m.positions[i] - Eigen::Vector3f(0.05f, 0.1f, 0.15f)).normalized());
    m.uvs.emplace_back(float(i) / 8.0f, 0.5f);
  }
  return m;
}

TEST(MeshWrite, ObjWithVertexColoursRoundTripsExactly) {
  const fs::path dir = test::freshOutputDir("mesh_write_obj_colours");
  Mesh m = colouredBox();
  m.uvs.clear();
  mesh::saveMesh((dir / "box.obj").string(), m);
  EXPECT_TRUE(fs::exists(dir / "box.mtl"));
  EXPECT_FALSE(fs::exists(dir / "box.png"));
  std::vector<std::string> warnings;
  const Mesh back = mesh::loadMesh((dir / "box.obj").string(), &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  // Shortest round-trip numbers: the floats come back bit for bit (the loader orders vertices by
  // first use and renormalises normals).
  ASSERT_EQ(back.positions.size(), m.positions.size());
  for (size_t i = 0; i < back.positions.size(); ++i) {
    const auto j = size_t(std::find(m.positions.begin(), m.positions.end(), back.positions[i]) - m.positions.begin());
    ASSERT_LT(j, m.positions.size()) << "vertex " << i << " is not one written";
    EXPECT_EQ(back.colors[i], m.colors[j]);
    EXPECT_TRUE(back.normals[i].isApprox(m.normals[j], 1e-6f));
  }
  EXPECT_EQ(test::triangleSet(back), test::triangleSet(m));
  EXPECT_TRUE(back.texture.empty());
}

TEST(MeshWrite, ObjWithTextureWritesMtlAndPng) {
  const fs::path dir = test::freshOutputDir("mesh_write_obj_texture");
  Mesh m = colouredBox();
  m.colors.clear();
  m.diffuse = Eigen::Vector3f(0.5f, 0.25f, 1.0f);
  m.texture = ImageRgb8(4, 2);
  for (int v = 0; v < 2; ++v)
    for (int u = 0; u < 4; ++u) m.texture.at(u, v, 0) = uint8_t(60 * u), m.texture.at(u, v, 1) = uint8_t(200 * v);
  mesh::saveMesh((dir / "Textured Box.OBJ").string(), m);  // spaces and upper case
  // OBJ readers split mtllib at spaces: the side files have none.
  ASSERT_TRUE(fs::exists(dir / "Textured_Box.png"));
  const std::string mtl = io::readTextFile((dir / "Textured_Box.mtl").string());
  EXPECT_NE(mtl.find("map_Kd Textured_Box.png"), std::string::npos) << mtl;
  std::vector<std::string> warnings;
  const Mesh back = mesh::loadMesh((dir / "Textured Box.OBJ").string(), &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  for (size_t i = 0; i < back.positions.size(); ++i) {
    const auto j = size_t(std::find(m.positions.begin(), m.positions.end(), back.positions[i]) - m.positions.begin());
    ASSERT_LT(j, m.positions.size());
    EXPECT_EQ(back.uvs[i], m.uvs[j]);
  }
  EXPECT_EQ(back.diffuse, m.diffuse);
  ASSERT_EQ(back.texture.width, 4);
  EXPECT_EQ(back.texture.data, m.texture.data);
  EXPECT_EQ(test::triangleSet(back), test::triangleSet(m));
}

TEST(MeshWrite, PlyKeepsVertexColours) {
  const fs::path dir = test::freshOutputDir("mesh_write_ply");
  const Mesh m = colouredBox();
  mesh::saveMesh((dir / "box.ply").string(), m);
  const Mesh back = mesh::loadMesh((dir / "box.ply").string());
  ASSERT_EQ(back.positions.size(), m.positions.size());
  for (size_t i = 0; i < m.positions.size(); ++i) {
    EXPECT_EQ(back.positions[i], m.positions[i]);
    EXPECT_LE((back.colors[i] - m.colors[i]).cwiseAbs().maxCoeff(), 0.5f / 255.0f);  // 8-bit colours
  }
  EXPECT_EQ(back.triangles, m.triangles);
}

TEST(MeshWrite, ObjWithoutNormalsOrColoursUsesPlainFaces) {
  const fs::path dir = test::freshOutputDir("mesh_write_plain");
  const test::Box box;
  Mesh m;
  m.positions = box.v;
  m.triangles = box.quads_as_tris;
  mesh::saveMesh((dir / "plain.obj").string(), m);
  const std::string text = io::readTextFile((dir / "plain.obj").string());
  EXPECT_NE(text.find("\nf 1 3 4\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("vn"), std::string::npos);
  EXPECT_EQ(test::triangleSet(mesh::loadMesh((dir / "plain.obj").string())), test::triangleSet(m));
}

TEST(MeshWrite, BadInputIsRefusedWithThePath) {
  const fs::path dir = test::freshOutputDir("mesh_write_bad");
  const std::string stl = (dir / "box.stl").string();
  try {
    mesh::saveMesh(stl, colouredBox());
    FAIL() << "writing .stl must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(stl + ": cannot write meshes as '.stl' (use .ply or .obj)"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(mesh::saveMesh((dir / "empty.obj").string(), Mesh{}), Error);
  Mesh broken = colouredBox();
  broken.colors.pop_back();
  EXPECT_THROW(mesh::saveMesh((dir / "broken.obj").string(), broken), Error);
  EXPECT_FALSE(fs::exists(dir / "empty.obj"));
}

}  // namespace
}  // namespace vklabel
