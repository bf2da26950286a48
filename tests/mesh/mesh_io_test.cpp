// Loaders and the PLY writer: every format yields the same geometry, real YCB meshes load fast
// and at the right size, bad input fails with file and line.
#include <gtest/gtest.h>

#include <chrono>
#include <sstream>

#include "core/io/image_io.h"
#include "core/mesh/geometry.h"
#include "core/mesh/mesh_io.h"
#include "core/types/error.h"
#include "tests/mesh/mesh_test_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using test::Box;

constexpr auto& kQuads = Box::kQuads;

// The box as OBJ: quads with v/vt/vn (the last two with negative indices), a material with a
// 4x2 PNG texture.
std::string boxObj(const std::string& mtl) {
  std::ostringstream s;
  s << "# test box\nmtllib " << mtl << "\no box\n";
  for (const auto& p : Box().v) s << "v " << p.x() << " " << p.y() << " " << p.z() << "\n";
  s << "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
  s << "vn 0 0 -1\nvn 0 0 1\nvn 0 -1 0\nvn 0 1 0\nvn -1 0 0\nvn 1 0 0\n";
  s << "usemtl boxmat\ns off\n";
  for (int f = 0; f < 6; ++f) {
    s << "f";
    for (int k = 0; k < 4; ++k) {
      const int v = kQuads[f][k];
      if (f < 4) s << " " << v + 1 << "/" << k + 1 << "/" << f + 1;
      else s << " " << v - 8 << "/" << k - 4 << "/" << f - 6;
    }
    s << "\r\n";  // Windows line ends are fine too
  }
  return s.str();
}

fs::path writeTexturedBox(const fs::path& dir) {
  ImageRgb8 tex(4, 2);
  for (int v = 0; v < 2; ++v)
    for (int u = 0; u < 4; ++u) tex.at(u, v, 0) = uint8_t(60 * u), tex.at(u, v, 1) = uint8_t(200 * v), tex.at(u, v, 2) = 7;
  io::writePngRgb8((dir / "tex.png").string(), tex);
  test::writeFile(dir / "box.mtl", "newmtl boxmat\nKa 1 1 1\nKd 0.5 0.25 1.0\nmap_Kd -s 1 1 1 tex.png\n");
  test::writeFile(dir / "box.obj", boxObj("box.mtl"));
  return dir / "box.obj";
}

std::string plyAsciiBox() {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\ncomment box\nelement vertex 8\nproperty float x\nproperty float y\n"
       "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
       "element face 6\nproperty list uchar int vertex_indices\nelement edge 1\n"
       "property int vertex1\nproperty int vertex2\nend_header\n";
  for (const auto& p : Box().v) s << p.x() << " " << p.y() << " " << p.z() << " 255 0 51\n";
  for (const auto& q : kQuads) s << "4 " << q[0] << " " << q[1] << " " << q[2] << " " << q[3] << "\n";
  s << "0 1\n";
  return s.str();
}

// Binary PLY in either byte order, with double positions, normals and uint32 indices, and a
// per-face list property that must be skipped.
std::string plyBinaryBox(bool big) {
  const Box box;
  std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                  " 1.0\nelement vertex 8\nproperty double x\nproperty double y\nproperty double z\n"
                  "property float nx\nproperty float ny\nproperty float nz\nproperty float s\nproperty float t\n"
                  "element face 12\nproperty list uint8 uint32 vertex_indices\nproperty list uchar float texcoord\n"
                  "end_header\n";
  for (const auto& p : box.v) {
    for (int k = 0; k < 3; ++k) test::append(s, double(p[k]), big);
    const Eigen::Vector3f n = (p - Eigen::Vector3f(0.05f, 0.1f, 0.15f)).normalized();
    for (int k = 0; k < 3; ++k) test::append(s, n[k], big);
    test::append(s, 0.25f, big), test::append(s, 0.75f, big);
  }
  for (const auto& t : box.quads_as_tris) {
    test::append(s, uint8_t(3), big);
    for (int k = 0; k < 3; ++k) test::append(s, uint32_t(t[k]), big);
    test::append(s, uint8_t(2), big), test::append(s, 0.5f, big), test::append(s, 0.5f, big);
  }
  return s;
}

std::string stlAsciiBox() {
  const Box box;
  std::ostringstream s;
  s << "solid box\n";
  for (const auto& t : box.quads_as_tris) {
    s << "  facet normal 0 0 0\n    outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& p = box.v[size_t(t[k])];
      s << "      vertex " << p.x() << " " << p.y() << " " << p.z() << "\n";
    }
    s << "    endloop\n  endfacet\n";
  }
  s << "endsolid box\n";
  return s.str();
}

std::string stlBinaryBox() {
  const Box box;
  std::string s = "solid but binary";  // binary files may start with "solid": the size decides
  s.resize(80, ' ');
  test::append(s, uint32_t(box.quads_as_tris.size()));
  for (const auto& t : box.quads_as_tris) {
    for (int k = 0; k < 3; ++k) test::append(s, 0.0f);
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) test::append(s, box.v[size_t(t[k])][c]);
    test::append(s, uint16_t(0));
  }
  return s;
}

// The message of the Error that f throws ("" when it does not throw).
template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void expectUnitNormals(const Mesh& m) {
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (const auto& n : m.normals) ASSERT_NEAR(n.norm(), 1.0f, 1e-5f);
}

TEST(MeshIo, ObjWithTextureMaterialAndPolygons) {
  const fs::path dir = test::freshOutputDir("mesh_obj_textured");
  std::vector<std::string> warnings;
  const Mesh m = mesh::loadMesh(writeTexturedBox(dir).string(), &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  EXPECT_EQ(m.name, "box");
  EXPECT_EQ(m.triangles.size(), 12u);      // 6 quads as fans
  EXPECT_EQ(m.positions.size(), 24u);      // unwelded: 6 faces x 4 distinct (v, vt, vn)
  ASSERT_EQ(m.uvs.size(), m.positions.size());
  EXPECT_TRUE(m.colors.empty());
  EXPECT_EQ(m.texture.width, 4);
  EXPECT_EQ(m.texture.height, 2);
  EXPECT_EQ(m.texture.at(3, 1, 0), 180);
  EXPECT_TRUE(m.diffuse.isApprox(Eigen::Vector3f(0.5f, 0.25f, 1.0f)));
  expectUnitNormals(m);
  // Corner normals are those of the file: the face's, on every one of its vertices.
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f a = m.positions[size_t(t[0])];
    const Eigen::Vector3f face = (m.positions[size_t(t[1])] - a).cross(m.positions[size_t(t[2])] - a).normalized();
    for (int k = 0; k < 3; ++k) EXPECT_GT(m.normals[size_t(t[k])].dot(face), 0.999f);
  }
  EXPECT_EQ(test::triangleSet(m).size(), 12u);
}

TEST(MeshIo, ObjCornerForms) {
  const fs::path dir = test::freshOutputDir("mesh_obj_forms");
  test::writeFile(dir / "forms.obj",
                  "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nvn nan nan nan\n"
                  "f 1 2 3\n"           // positions only
                  "f 2//1 4//2 3//1\n"  // v//vn; a NaN normal (as in real YCB scans) is recomputed
                  "f -4/-3 -3/-2 -2/-1\n");  // v/vt, relative
  const Mesh m = mesh::loadMesh((dir / "forms.obj").string());
  EXPECT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.positions.size(), 9u);
  EXPECT_EQ(m.uvs.size(), 9u);  // zero where a corner has no vt
  expectUnitNormals(m);
  for (const auto& n : m.normals) EXPECT_GT(n.z(), 0.999f);  // computed or given: all +z
  EXPECT_TRUE(m.texture.empty());
}

TEST(MeshIo, AllFormatsGiveTheSameGeometry) {
  const fs::path dir = test::freshOutputDir("mesh_formats");
  const auto reference = test::triangleSet(mesh::loadMesh(writeTexturedBox(dir).string()));
  test::writeFile(dir / "ascii.ply", plyAsciiBox());
  test::writeFile(dir / "le.ply", plyBinaryBox(false));
  test::writeFile(dir / "be.PLY", plyBinaryBox(true));
  test::writeFile(dir / "ascii.stl", stlAsciiBox());
  test::writeFile(dir / "binary.stl", stlBinaryBox());
  for (const char* name : {"ascii.ply", "le.ply", "be.PLY", "ascii.stl", "binary.stl"}) {
    SCOPED_TRACE(name);
    const Mesh m = mesh::loadMesh((dir / name).string());
    EXPECT_EQ(test::triangleSet(m), reference);
    EXPECT_NEAR(mesh::surfaceArea(m), Box().area(), 1e-6);
    expectUnitNormals(m);
  }
  const Mesh ascii = mesh::loadMesh((dir / "ascii.ply").string());
  EXPECT_EQ(ascii.positions.size(), 8u);
  ASSERT_EQ(ascii.colors.size(), 8u);
  EXPECT_TRUE(ascii.colors[0].isApprox(Eigen::Vector3f(1.0f, 0.0f, 0.2f)));
  const Mesh be = mesh::loadMesh((dir / "be.PLY").string());
  ASSERT_EQ(be.uvs.size(), 8u);
  EXPECT_EQ(be.uvs[3], Eigen::Vector2f(0.25f, 0.75f));
  EXPECT_TRUE(be.normals[7].isApprox(Eigen::Vector3f(1, 2, 3).normalized(), 1e-5f));  // the file's
  // STL is welded: 8 corners, not 36.
  EXPECT_EQ(mesh::loadMesh((dir / "binary.stl").string()).positions.size(), 8u);
  EXPECT_EQ(mesh::loadMesh((dir / "ascii.stl").string()).positions.size(), 8u);
}

TEST(MeshIo, PlyWriteReadRoundTrip) {
  const fs::path dir = test::freshOutputDir("mesh_ply_roundtrip");
  const Mesh m = mesh::loadMesh(writeTexturedBox(dir).string());
  mesh::writePly((dir / "out.ply").string(), m);
  const Mesh r = mesh::loadMesh((dir / "out.ply").string());
  ASSERT_EQ(r.positions.size(), m.positions.size());
  EXPECT_EQ(r.triangles, m.triangles);
  EXPECT_EQ(r.positions, m.positions);
  EXPECT_EQ(r.uvs, m.uvs);
  for (size_t i = 0; i < m.normals.size(); ++i) EXPECT_TRUE(r.normals[i].isApprox(m.normals[i], 1e-6f));
  // Colours come from the texture at each UV (nearest texel, v up).
  ASSERT_EQ(r.colors.size(), m.positions.size());
  for (size_t i = 0; i < m.uvs.size(); ++i) {
    const int u = std::min(3, int(m.uvs[i].x() * 4)), v = std::min(1, int((1 - m.uvs[i].y()) * 2));
    EXPECT_NEAR(r.colors[i].x(), m.texture.at(u, v, 0) / 255.0f, 1e-6f);
    EXPECT_NEAR(r.colors[i].y(), m.texture.at(u, v, 1) / 255.0f, 1e-6f);
  }
  // Millimetres for BOP.
  mesh::writePly((dir / "mm.ply").string(), m, 1000.0);
  const Mesh mm = mesh::loadMesh((dir / "mm.ply").string());
  for (size_t i = 0; i < m.positions.size(); ++i) EXPECT_TRUE(mm.positions[i].isApprox(m.positions[i] * 1000.0f));
  EXPECT_TRUE(mesh::unitWarning(mm).has_value());
}

TEST(MeshIo, RealYcbMesh) {
  VKLABEL_REQUIRE_DATA(obj, "ycb-models/003_cracker_box/textured.obj");
  std::vector<std::string> warnings;
  const auto t0 = std::chrono::steady_clock::now();
  const Mesh m = mesh::loadMesh(obj.string(), &warnings);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("003_cracker_box: %zu vertices, %zu triangles, texture %dx%d, loaded in %.1f ms\n", m.positions.size(),
              m.triangles.size(), m.texture.width, m.texture.height, ms);
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(m.triangles.size(), 16384u);
  EXPECT_FALSE(m.texture.empty());
  EXPECT_EQ(m.uvs.size(), m.positions.size());
  expectUnitNormals(m);
  // google_16k frame: 7.2 x 16.4 x 21.3 cm, standing on z ~ 0.
  const MeshBounds b = mesh::bounds(m);
  EXPECT_NEAR(b.extent().x(), 0.072, 0.003);
  EXPECT_NEAR(b.extent().y(), 0.164, 0.003);
  EXPECT_NEAR(b.extent().z(), 0.213, 0.003);
  EXPECT_NEAR(b.min.z(), 0.0, 0.005);
  EXPECT_FALSE(mesh::unitWarning(m).has_value());
  // The load time is printed, not asserted: speed is checked by benchmark commands, and a timed
  // assertion fails on a shared machine under load.
}

TEST(MeshIo, UnitWarning) {
  Mesh m = mesh::loadMesh(writeTexturedBox(test::freshOutputDir("mesh_units")).string());
  EXPECT_FALSE(mesh::unitWarning(m).has_value());
  for (auto& p : m.positions) p *= 1000.0f;
  const auto mm = mesh::unitWarning(m);
  ASSERT_TRUE(mm.has_value());
  EXPECT_NE(mm->find("millimetres"), std::string::npos) << *mm;
  EXPECT_NE(mm->find("374.2 m"), std::string::npos) << *mm;  // diagonal of 100 x 200 x 300
  EXPECT_NE(mm->find("scale by 0.001"), std::string::npos) << *mm;
  for (auto& p : m.positions) p *= 1e-6f;
  const auto tiny = mesh::unitWarning(m);
  ASSERT_TRUE(tiny.has_value());
  EXPECT_NE(tiny->find("0.37 mm"), std::string::npos) << *tiny;
}

TEST(MeshIo, BadInputNamesFileAndLine) {
  const fs::path dir = test::freshOutputDir("mesh_bad");
  const auto load = [&](const std::string& name, const std::string& text) {
    test::writeFile(dir / name, text);
    return errorOf([&] { mesh::loadMesh((dir / name).string()); });
  };
  auto has = [](const std::string& msg, const std::string& part) {
    EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
  };
  std::string e = load("num.obj", "v 0 0 0\nv 1 0 0\nv 1 abc 0\nf 1 2 3\n");
  has(e, "num.obj:3: bad number 'abc'");
  e = load("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n");
  has(e, "range.obj:5: vertex index 4 out of range");
  e = load("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
  has(e, "zero.obj:4: bad vertex index '0'");
  e = load("vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n");
  has(e, "vt.obj:5: texture coordinate index 2 out of range");
  e = load("two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n");
  has(e, "two.obj:3: a face needs at least 3 vertices");
  e = load("empty.obj", "# nothing\nv 0 0 0\n");
  has(e, "empty.obj: mesh has no triangles");
  e = load("empty.stl", "solid x\nendsolid x\n");
  has(e, "empty.stl: mesh has no triangles");
  e = load("bad.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n");
  has(e, "bad.stl:5: expected 'vertex x y z'");
  e = load("garbage.stl", "hello");
  has(e, "garbage.stl: not an STL file");
  e = load("range.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                        "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  has(e, "range.ply:13: face 0: vertex index 3 out of range (3 vertices)");
  e = load("short.ply", std::string("ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
                                    "property float y\nproperty float z\nend_header\n") + std::string(12, '\0'));
  has(e, "short.ply: element 'vertex' declares 2 rows, but the 12 bytes after the header hold at most 1");
  e = load("fmt.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n");
  has(e, "fmt.ply:2: unknown format");
  e = load("x.off", "OFF\n");
  has(e, "x.off: unsupported mesh format '.off'");
  has(errorOf([&] { mesh::loadMesh((dir / "missing.obj").string()); }), "missing.obj: no such file");
}

TEST(MeshIo, MissingTextureIsAWarning) {
  const fs::path dir = test::freshOutputDir("mesh_missing_texture");
  const fs::path obj = writeTexturedBox(dir);
  fs::remove(dir / "tex.png");
  std::vector<std::string> warnings;
  const Mesh m = mesh::loadMesh(obj.string(), &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("box.mtl"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("tex.png"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("not found"), std::string::npos) << warnings[0];
  EXPECT_TRUE(m.texture.empty());
  EXPECT_TRUE(m.diffuse.isApprox(Eigen::Vector3f(0.5f, 0.25f, 1.0f)));  // Kd still applies
  EXPECT_EQ(m.triangles.size(), 12u);

  // A missing .mtl is a warning too; the mesh keeps the default colour.
  fs::remove(dir / "box.mtl");
  warnings.clear();
  const Mesh plain = mesh::loadMesh(obj.string(), &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("box.mtl: material file not found"), std::string::npos) << warnings[0];
  EXPECT_TRUE(plain.diffuse.isApprox(Mesh().diffuse));
}

}  // namespace
}  // namespace vklabel
