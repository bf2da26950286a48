// The one PLY codec (core/io/ply.h): what writePly lays out, and readPly reading it back with the
// scalar properties a surfel map carries. Meshes and scene clouds test their own use of it
// (tests/mesh, tests/align).
#include <gtest/gtest.h>

#include <filesystem>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include "core/io/files.h"
#include "core/io/ply.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

io::PlyData twoVertices() {
  io::PlyData ply;
  ply.positions = {{0.1f, -0.2f, 1.5f}, {2.0f, 0.0f, -0.25f}};
  ply.normals = {{0.0f, 0.0f, -1.0f}, {0.6f, 0.8f, 0.0f}};
  ply.colors = {{1.0f, 0.2f, 0.0f}, {20 / 255.0f, 1.5f, -0.1f}};  // clamped to [0, 1] when written
  ply.scalars = {{.name = "radius", .values = {0.004f, 0.0125f}}, {.name = "confidence", .values = {3.0f, 12.5f}}};
  return ply;
}

TEST(Ply, WritesTheSurfelMapLayoutAndReadsItBack) {
  const fs::path dir = test::freshOutputDir("io-ply");
  const std::string path = (dir / "map.ply").string();
  io::writePly(path, twoVertices(), {.comment = "vklabel surfel map: world = first camera, metres"});
  const std::string text = io::readTextFile(path);
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment vklabel surfel map: world = first camera, metres\n"
      "element vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "property float radius\nproperty float confidence\nend_header\n";
  ASSERT_EQ(text.substr(0, header.size()), header);
  EXPECT_EQ(text.size(), header.size() + 2 * 35) << "12 + 12 + 3 + 4 + 4 bytes a vertex";
  EXPECT_EQ(uint8_t(text[header.size() + 24]), 255);
  EXPECT_EQ(uint8_t(text[header.size() + 25]), 51);

  const io::PlyData r = io::readPly(path);
  const io::PlyData w = twoVertices();
  EXPECT_EQ(r.positions, w.positions);
  EXPECT_EQ(r.normals, w.normals);
  ASSERT_EQ(r.colors.size(), 2u);
  EXPECT_TRUE(r.colors[1].isApprox(Eigen::Vector3f(20 / 255.0f, 1.0f, 0.0f))) << r.colors[1].transpose();
  EXPECT_TRUE(r.uvs.empty());
  EXPECT_TRUE(r.triangles.empty());
  ASSERT_NE(r.scalar("radius"), nullptr);
  EXPECT_EQ(r.scalar("radius")->values, w.scalars[0].values);
  ASSERT_NE(r.scalar("confidence"), nullptr);
  EXPECT_EQ(r.scalar("confidence")->values, w.scalars[1].values);
  EXPECT_EQ(r.scalar("alpha"), nullptr);
  EXPECT_TRUE(r.hasVertexProperty("nz"));
  EXPECT_FALSE(r.hasVertexProperty("texture_u"));
}

TEST(Ply, FacesAndTextureCoordinates) {
  const fs::path dir = test::freshOutputDir("io-ply-faces");
  io::PlyData ply;
  ply.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  ply.uvs = {{0, 0}, {1, 0}, {0, 1}};
  ply.triangles = {{0, 1, 2}};
  io::writePly((dir / "tri.ply").string(), ply, {.face_element = true});
  const io::PlyData r = io::readPly((dir / "tri.ply").string());
  EXPECT_EQ(r.positions, ply.positions);
  EXPECT_EQ(r.uvs, ply.uvs);
  EXPECT_EQ(r.triangles, ply.triangles);
  EXPECT_TRUE(r.normals.empty());
  EXPECT_TRUE(r.colors.empty());
  EXPECT_TRUE(r.scalars.empty());
}

TEST(Ply, AsciiAliasesAndPolygons) {
  const fs::path dir = test::freshOutputDir("io-ply-ascii");
  std::ofstream(dir / "quad.ply") << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                     "property float z\nproperty uchar diffuse_red\nproperty float s\nproperty float t\n"
                                     "property float intensity\nelement face 1\nproperty list uchar int vertex_index\n"
                                     "end_header\n0 0 0 255 0 0 0.5\n1 0 0 0 1 0 1\n1 1 0 0 1 1 2\n0 1 0 51 0 1 4\n"
                                     "4 0 1 2 3\n";
  const io::PlyData r = io::readPly((dir / "quad.ply").string());
  ASSERT_EQ(r.positions.size(), 4u);
  ASSERT_EQ(r.colors.size(), 4u);
  EXPECT_EQ(r.colors[0], Eigen::Vector3f(1, 0, 0)) << "green and blue read as 0 when absent";
  EXPECT_FLOAT_EQ(r.colors[3].x(), 0.2f);
  EXPECT_EQ(r.uvs[2], Eigen::Vector2f(1, 1));
  EXPECT_EQ(r.triangles, (std::vector<Eigen::Vector3i>{{0, 1, 2}, {0, 2, 3}})) << "a quad becomes a fan";
  ASSERT_NE(r.scalar("intensity"), nullptr);
  EXPECT_EQ(r.scalar("intensity")->values, (std::vector<float>{0.5f, 1, 2, 4}));
}

// Hostile headers (issue #27's bad-input campaign): each is refused at once with the file named,
// never a spin through rows of nothing or an allocation sized from the header.
std::string readError(const fs::path& path) {
  try {
    io::readPly(path.string());
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Ply, RowCountsTheFileCannotHoldAreRefused) {
  const fs::path dir = test::freshOutputDir("io-ply-counts");
  const std::string vertex = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n";
  std::ofstream(dir / "junk.ply") << "ply\nformat binary_little_endian 1.0\n" << vertex
                                  << "element junk 18446744073709551615\nend_header\n" << std::string(12, '\0');
  EXPECT_NE(readError(dir / "junk.ply").find("'junk' has 18446744073709551615 rows but no properties"), std::string::npos)
      << readError(dir / "junk.ply");
  std::ofstream(dir / "huge.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
                                     "property float x\nproperty float y\nproperty float z\nend_header\n"
                                  << std::string(24, '\0');
  const std::string huge = readError(dir / "huge.ply");
  EXPECT_NE(huge.find("huge.ply: element 'vertex' declares 4000000000 rows"), std::string::npos) << huge;
  EXPECT_NE(huge.find("hold at most 2"), std::string::npos) << huge;
  std::ofstream(dir / "ascii.ply") << "ply\nformat ascii 1.0\n" << vertex << "element face 99999999999\n"
                                   << "property list uchar int vertex_indices\nend_header\n0 0 0\n";
  EXPECT_NE(readError(dir / "ascii.ply").find("declares 99999999999 rows"), std::string::npos);
}

TEST(Ply, NonFiniteBinaryVerticesAreRefusedAsInAscii) {
  const fs::path dir = test::freshOutputDir("io-ply-nan");
  io::PlyData ply;
  ply.positions = {{0, 0, 1}, {std::nanf(""), 0, 1}};
  io::writePly((dir / "nan.ply").string(), ply);
  const std::string nan = readError(dir / "nan.ply");
  EXPECT_NE(nan.find("nan.ply: vertex 1: a value that is not a finite number"), std::string::npos) << nan;
  ply.positions[1] = {0, 0, 1};
  ply.normals = {{0, 0, 1}, {0, std::numeric_limits<float>::infinity(), 0}};
  io::writePly((dir / "inf.ply").string(), ply);
  EXPECT_NE(readError(dir / "inf.ply").find("vertex 1: a value that is not a finite number"), std::string::npos);
}

}  // namespace
}  // namespace vklabel
