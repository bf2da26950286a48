// `vklabel mesh SCENE --object NAME ...` without the mesh command: the options as parsed, and
// runMeshObject on a scene mesh, writing into an object library.
#include <gtest/gtest.h>

#include "core/mesh/geometry.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "core/synth/synth.h"
#include "core/types/error.h"
#include "tests/mesh/cutout_test_util.h"
#include "tests/support/test_support.h"
#include "tools/vklabel/mesh_object.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

// A scene folder with a table frame, and its mesh: a 0.08 x 0.05 x 0.1 m box on the table at
// (0.1, 0, 0) world (the table frame is the world shifted up by 0.7 m).
struct ScanScene {
  scene::Scene scene;
  Mesh mesh;
  explicit ScanScene(const fs::path& dir, bool with_table = true) {
    scene.folder = dir.string();
    scene.files.log = "log";
    if (with_table) scene.T_world_table = Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.7));
    scene::saveScene(scene);
    scene = scene::loadScene(dir.string());
    const Eigen::Isometry3d T = Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.7));
    test::appendMesh(mesh, test::tableGrid(0.3f, 12), T);
    test::appendMesh(mesh, synth::makeBox({0.08f, 0.05f, 0.1f}), T * Eigen::Translation3d(0.1, 0, 0.05));
  }
};

std::shared_ptr<cli::MeshObjectOptions> parse(const std::string& args) {
  auto o = std::make_shared<cli::MeshObjectOptions>();
  CLI::App app;
  cli::addMeshObjectOptions(app, o);
  app.parse(args, false);
  return o;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(MeshObject, OptionsParseWithDefaultsInHelp) {
  const auto o = parse("--object cup --click 0.1,0.2,0.75 --radius 0.1 --triangles 500 --object-format obj");
  EXPECT_EQ(o->object, "cup");
  EXPECT_EQ(o->click, "0.1,0.2,0.75");
  EXPECT_DOUBLE_EQ(o->radius_m, 0.1);
  EXPECT_EQ(o->triangles, 500u);
  EXPECT_EQ(o->format, "obj");
  EXPECT_THROW(parse("--object cup --click 0,0,0 --box 0,0,0,1,1,1"), CLI::ParseError);  // one crop only
  EXPECT_THROW(parse("--click 0,0,0"), CLI::ParseError);                                 // needs --object
  EXPECT_THROW(parse("--object cup --click 0,0,0 --object-format stl"), CLI::ParseError);
  auto o2 = std::make_shared<cli::MeshObjectOptions>();
  CLI::App app;
  cli::addMeshObjectOptions(app, o2);
  const std::string help = app.help();
  EXPECT_NE(help.find("0.15"), std::string::npos) << help;   // --radius
  EXPECT_NE(help.find("20000"), std::string::npos) << help;  // --triangles
}

TEST(MeshObject, AddsTheCutOutToTheLibrary) {
  const fs::path dir = test::freshOutputDir("mesh_object_add");
  const ScanScene s(dir / "scene");
  const auto o = parse("--object box --click 0.1,0.01,0.8 --library " + (dir / "lib").string());
  EXPECT_EQ(cli::runMeshObject(*o, s.scene, s.mesh), 0);
  const fs::path file = dir / "lib" / "object_data.yaml";
  ASSERT_TRUE(fs::exists(dir / "lib" / "box" / "box.ply"));
  mesh::ObjectLibrary lib = mesh::ObjectLibrary::load(file.string());
  const ObjectClass& box = lib.get("box");
  EXPECT_EQ(box.label, 1);
  const Mesh m = mesh::loadObjectMesh(box);
  EXPECT_TRUE(mesh::bounds(m).extent().isApprox(Eigen::Vector3f(0.08f, 0.05f, 0.1f), 1e-5f));
  EXPECT_TRUE(mesh::isClosedAndOutward(m));
  EXPECT_EQ(m.colors.size(), m.positions.size());
  // The scene had no library: it now uses the one its object went into, so 'align' can run next.
  EXPECT_EQ(fs::path(scene::libraryPath(scene::loadScene((dir / "scene").string()))).lexically_normal(),
            fs::absolute(file).lexically_normal());

  // A second object as OBJ takes the next label; the same name again is refused before writing.
  const auto again = parse("--object box2 --box 0.05,-0.03,0,0.15,0.03,0.2 --object-format obj --library " +
                           (dir / "lib").string());
  cli::runMeshObject(*again, s.scene, s.mesh);
  EXPECT_TRUE(fs::exists(dir / "lib" / "box2" / "box2.obj"));
  EXPECT_TRUE(fs::exists(dir / "lib" / "box2" / "box2.mtl"));
  const mesh::ObjectLibrary lib2 = mesh::ObjectLibrary::load(file.string());
  EXPECT_EQ(lib2.get("box2").label, 2);
  const Mesh m2 = mesh::loadObjectMesh(lib2.get("box2"));
  EXPECT_TRUE(mesh::isClosedAndOutward(m2));
  EXPECT_EQ(m2.colors.size(), m2.positions.size());
  EXPECT_NE(errorOf([&] { cli::runMeshObject(*o, s.scene, s.mesh); }).find("object 'box' exists (label 1)"),
            std::string::npos);

  // A scene with a library keeps it when the object goes into another one.
  const ScanScene other(dir / "other");
  cli::runMeshObject(*parse("--object cup --click 0.1,0.01,0.8 --library " + (dir / "lib2").string()), other.scene,
                     other.mesh);
  const scene::Scene with_lib = scene::loadScene((dir / "other").string());
  cli::runMeshObject(*parse("--object cup --click 0.1,0.01,0.8 --library " + (dir / "lib3").string()), with_lib,
                     other.mesh);
  EXPECT_EQ(fs::path(scene::libraryPath(scene::loadScene((dir / "other").string()))).lexically_normal(),
            fs::absolute(dir / "lib2" / "object_data.yaml").lexically_normal());
  EXPECT_TRUE(fs::exists(dir / "lib3" / "cup" / "cup.ply"));
}

TEST(MeshObject, ErrorsSayWhatIsMissing) {
  const fs::path dir = test::freshOutputDir("mesh_object_errors");
  const ScanScene no_table(dir / "no_table", false);
  const auto o = parse("--object box --click 0.1,0.01,0.8");
  // The command it names is one that runs: the scene comes before 'table'.
  EXPECT_NE(errorOf([&] { cli::runMeshObject(*o, no_table.scene, no_table.mesh); })
                .find("run 'vklabel align " + no_table.scene.folder + " table --frame N --pixel u,v'"),
            std::string::npos);
  const ScanScene s(dir / "scene");
  EXPECT_NE(errorOf([&] { cli::runMeshObject(*o, s.scene, s.mesh); }).find("no object library to add 'box' to; pass --library"),
            std::string::npos);
  const auto no_crop = parse("--object box --library " + (dir / "lib").string());
  EXPECT_NE(errorOf([&] { cli::runMeshObject(*no_crop, s.scene, s.mesh); }).find("either --click"), std::string::npos);
  const auto bad_box = parse("--object box --box 0,0,0,1,1 --library " + (dir / "lib").string());
  EXPECT_NE(errorOf([&] { cli::runMeshObject(*bad_box, s.scene, s.mesh); }).find("is not six numbers"),
            std::string::npos);
  const auto off = parse("--object box --click 0.25,0.25,0.7 --radius 0.02 --library " + (dir / "lib").string());
  EXPECT_NE(errorOf([&] { cli::runMeshObject(*off, s.scene, s.mesh); }).find("no surface of the scene mesh"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "lib" / "object_data.yaml"));  // nothing written on failure
}

}  // namespace
}  // namespace vklabel
