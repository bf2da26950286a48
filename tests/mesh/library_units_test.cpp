// Object libraries for any mesh folder: the `scale` key (millimetre meshes), the refusal of
// implausibly large meshes without one, folders of loose meshes, and LabelFusion's .vtp libraries.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>

#include "core/mesh/geometry.h"
#include "core/mesh/object_library.h"
#include "core/types/error.h"
#include "tests/mesh/mesh_test_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using mesh::ObjectLibrary;

// A 100 x 200 mm right triangle, in millimetres.
const char* kMillimetreObj = "v 0 0 0\nv 100 0 0\nv 0 200 0\nf 1 2 3\n";

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

void expectHas(const std::string& message, const std::string& part) {
  EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
}

TEST(LibraryUnits, ScaleKeyAppliedOnLoadAndSaved) {
  const fs::path dir = test::freshOutputDir("mesh_library_scale");
  test::writeFile(dir / "mm.obj", kMillimetreObj);
  test::writeFile(dir / "object_data.yaml", "part:\n  mesh: mm.obj\n  label: 3\n  scale: 0.001\n");
  const ObjectLibrary lib = ObjectLibrary::load((dir / "object_data.yaml").string());
  const ObjectClass& part = lib.get("part");
  ASSERT_TRUE(part.scale.has_value());
  EXPECT_EQ(*part.scale, 0.001);

  std::vector<std::string> warnings;
  const Mesh m = mesh::loadObjectMesh(part, &warnings);
  EXPECT_TRUE(warnings.empty()) << warnings.front();  // metres now: no unit warning
  EXPECT_EQ(m.name, "part");
  EXPECT_NEAR(mesh::bounds(m).extent().x(), 0.1f, 1e-7f);
  EXPECT_NEAR(mesh::bounds(m).extent().y(), 0.2f, 1e-7f);
  EXPECT_NEAR(m.normals[0].norm(), 1.0f, 1e-6f);

  // The cache applies it too, and keeps the file unscaled for path look-ups.
  mesh::MeshCache cache;
  EXPECT_NEAR(mesh::bounds(*cache.get(part)).extent().y(), 0.2f, 1e-7f);
  EXPECT_NEAR(mesh::bounds(*cache.get((dir / "mm.obj").string())).extent().y(), 200.0f, 1e-4f);
  EXPECT_EQ(cache.size(), 2u);

  lib.save((dir / "saved.yaml").string());
  std::ifstream in(dir / "saved.yaml");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  expectHas(text, "scale: 0.001");
  EXPECT_EQ(ObjectLibrary::load((dir / "saved.yaml").string()).get("part").scale, 0.001);

  for (const char* bad : {"0", "-1", "mm", "nan"}) {
    test::writeFile(dir / "bad.yaml", std::string("part:\n  mesh: mm.obj\n  label: 3\n  scale: ") + bad + "\n");
    expectHas(errorOf([&] { ObjectLibrary::load((dir / "bad.yaml").string()); }),
              "bad.yaml:4: object 'part': scale '" + std::string(bad) + "' is not a positive number");
  }
}

// The failure this replaces: "sampleSurface ... would give 7.95905e+09 points" deep in align.
TEST(LibraryUnits, MillimetreMeshWithoutScaleIsRefusedNamingTheFix) {
  const fs::path dir = test::freshOutputDir("mesh_library_mm");
  test::writeFile(dir / "drill.obj", kMillimetreObj);
  test::writeFile(dir / "object_data.yaml", "drill: {mesh: drill.obj, label: 1}\n");
  const ObjectLibrary lib = ObjectLibrary::load((dir / "object_data.yaml").string());
  const std::string e = errorOf([&] { mesh::loadObjectMesh(lib.get("drill")); });
  expectHas(e, "object 'drill': mesh '");
  expectHas(e, "drill.obj' is 100 x 200 x 0 m, too large for an object in metres");
  expectHas(e, "'scale: 0.001'");
  mesh::MeshCache cache;
  EXPECT_EQ(errorOf([&] { cache.get(lib.get("drill")); }), e);
}

TEST(LibraryUnits, FromFolderTakesLooseMeshesAndOneMeshFolders) {
  const fs::path dir = test::freshOutputDir("mesh_library_loose");
  const std::string tri = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n";
  test::writeFile(dir / "c_loose.obj", tri);
  test::writeFile(dir / "README.txt", "not a mesh");
  fs::create_directories(dir / "a_scan");
  test::writeFile(dir / "a_scan" / "model.PLY", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                                "property float y\nproperty float z\nelement face 1\n"
                                                "property list uchar int vertex_indices\nend_header\n"
                                                "0 0 0\n0.1 0 0\n0 0.1 0\n3 0 1 2\n");
  fs::create_directories(dir / "b_ycb" / "google_16k");
  test::writeFile(dir / "b_ycb" / "google_16k" / "textured.obj", tri);
  test::writeFile(dir / "b_ycb" / "google_16k" / "other.obj", tri);  // textured.obj wins
  const ObjectLibrary lib = ObjectLibrary::fromFolder(dir.string(), 0.5);
  ASSERT_EQ(lib.size(), 3u);
  EXPECT_EQ(lib.get("a_scan").label, 1);
  EXPECT_EQ(lib.get("b_ycb").label, 2);
  EXPECT_EQ(lib.get("c_loose").label, 3);
  EXPECT_EQ(fs::path(lib.get("a_scan").mesh_path).filename(), "model.PLY");
  EXPECT_EQ(lib.get("c_loose").scale, 0.5);

  fs::create_directories(dir / "d_two");
  test::writeFile(dir / "d_two" / "x.stl", "solid x\nendsolid x\n");
  test::writeFile(dir / "d_two" / "y.obj", tri);
  expectHas(errorOf([&] { ObjectLibrary::fromFolder(dir.string()); }),
            "d_two: 2 mesh files ('x.stl', 'y.obj', ...) and no textured.obj; keep one");
  fs::remove_all(dir / "d_two");
  test::writeFile(dir / "a_scan.stl", "solid x\nendsolid x\n");
  expectHas(errorOf([&] { ObjectLibrary::fromFolder(dir.string()); }), "object 'a_scan' has two meshes");
}

// LabelFusion's object_data.yaml as its repository ships it: .vtp meshes next to the file.
TEST(LibraryUnits, LabelFusionLibraryWithVtpMeshes) {
  const fs::path dir = test::freshOutputDir("mesh_library_vtp");
  fs::create_directories(dir / "object-meshes");
  const std::string vtp =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "<PolyData><Piece NumberOfPoints=\"3\" NumberOfPolys=\"1\">\n"
      "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 0.2 0 0 0 0.1 0"
      "</DataArray></Points>\n<Polys><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">0 1 2"
      "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">3</DataArray></Polys>\n"
      "</Piece></PolyData></VTKFile>\n";
  test::writeFile(dir / "object-meshes" / "drill_mesh.vtp", vtp);
  test::writeFile(dir / "object-meshes" / "phone_mesh.vtp", vtp);
  test::writeFile(dir / "object_data.yaml",
                  "drill:\n  mesh: object-meshes/drill_mesh.vtp\n  label: 1\n"
                  "phone:\n  mesh: object-meshes/phone_mesh.vtp\n  label: 2\n");
  const ObjectLibrary lib = ObjectLibrary::load((dir / "object_data.yaml").string());
  ASSERT_EQ(lib.size(), 2u);
  mesh::MeshCache cache;
  for (const ObjectClass& o : lib.objects()) {
    const auto m = cache.get(o);
    EXPECT_EQ(m->triangles.size(), 1u) << o.name;
    EXPECT_NEAR(mesh::surfaceArea(*m), 0.01, 1e-8) << o.name;
  }
}

}  // namespace
}  // namespace vklabel
