// `vklabel library init|add|list|use` and `fuse --library`, run as a user runs them: a library
// from a folder of millimetre meshes, errors that say how to fix them, and a scene that `align`
// accepts right after.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/mesh/mesh_io.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "tests/mesh/mesh_test_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

const char* kMillimetreObj = "v 0 0 0\nv 100 0 0\nv 0 200 0\nf 1 2 3\n";

std::string q(const fs::path& p) {
  std::string s = "'";  // (not "'" + ...: GCC 12 warns falsely on that, -Wrestrict)
  s += p.string();
  s += "'";
  return s;
}

std::string run(const std::string& args, int expected_rc) {
  std::string out;
  EXPECT_EQ(test::runCommand(test::vklabelBinary() + " " + args, &out), expected_rc) << args << "\n" << out;
  return out;
}

void expectHas(const std::string& out, const std::string& part) {
  EXPECT_NE(out.find(part), std::string::npos) << "'" << part << "' not in:\n" << out;
}

// Exit status 1 and one line "vklabel: error: ..." holding every part.
void expectError(const std::string& args, std::initializer_list<std::string> parts) {
  const std::string out = run(args, 1);
  EXPECT_EQ(out.rfind("vklabel: error: ", 0), 0u) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << "not one line:\n" << out;
  for (const auto& p : parts) expectHas(out, p);
}

fs::path meshFolder(const fs::path& dir) {
  fs::create_directories(dir / "meshes" / "box");
  test::writeFile(dir / "meshes" / "drill.obj", kMillimetreObj);
  test::writeFile(dir / "meshes" / "box" / "scan.obj", kMillimetreObj);
  return dir / "meshes";
}

TEST(LibraryCli, InitAddList) {
  const fs::path dir = test::freshOutputDir("mesh_library_cli");
  const fs::path meshes = meshFolder(dir), lib = dir / "lib";

  // Millimetre meshes without --scale: refused before anything is written, naming the fix.
  expectError("library init " + q(lib) + " --meshes " + q(meshes),
              {"object 'box'", "too large for an object in metres", "--scale 0.001"});
  EXPECT_FALSE(fs::exists(lib / "object_data.yaml"));

  std::string out = run("library init " + q(lib) + " --meshes " + q(meshes) + " --scale 0.001", 0);
  expectHas(out, "    1  box");
  expectHas(out, "    2  drill");
  expectHas(out, "2 objects, labels 1..2 in sorted name order");
  const mesh::ObjectLibrary made = mesh::ObjectLibrary::load((lib / "object_data.yaml").string());
  EXPECT_EQ(made.get("drill").label, 2);
  EXPECT_EQ(made.get("drill").scale, 0.001);
  expectError("library init " + q(lib) + " --meshes " + q(meshes), {"object_data.yaml: exists", "--force"});

  run("library add " + q(lib) + " mug " + q(meshes / "drill.obj") + " --scale 0.001 --class-name 'coffee mug'", 0);
  run("library add " + q(lib / "object_data.yaml") + " can " + q(meshes / "drill.obj") + " --label 40 --scale 0.001", 0);
  const mesh::ObjectLibrary added = mesh::ObjectLibrary::load((lib / "object_data.yaml").string());
  EXPECT_EQ(added.get("mug").label, 3);  // the next free label
  EXPECT_EQ(added.get("mug").class_name, "coffee mug");
  EXPECT_EQ(added.get("can").label, 40);
  expectError("library add " + q(lib) + " jug " + q(meshes / "drill.obj") + " --label 2 --scale 0.001",
              {"label 2 is already used by object 'drill'", "pass another --label"});
  expectError("library add " + q(lib) + " mug " + q(meshes / "drill.obj") + " --scale 0.001",
              {"object 'mug' exists (label 3)"});
  expectError("library add " + q(lib) + " jug " + q(meshes / "nope.obj"), {"nope.obj: no such mesh file"});
  expectError("library add " + q(lib) + " jug " + q(meshes / "drill.obj"), {"object 'jug'", "'scale: 0.001'"});

  out = run("library list " + q(lib), 0);
  expectHas(out, "name                         label  scale    symmetry   triangles  extent_m");
  expectHas(out, "drill                            2  0.001    none               1  0.100 x 0.200 x 0.000");
  expectHas(out, "can                             40  0.001");

  // A broken file: named with its line.
  test::writeFile(dir / "bad.yaml", "drill:\n  mesh: meshes/drill.obj\n  label: 1\n  colour: red\n");
  expectError("library list " + q(dir / "bad.yaml"), {"bad.yaml:4: object 'drill': unknown key 'colour'"});
}

TEST(LibraryCli, SceneGetsItsLibraryAndAlignSaysHow) {
  const fs::path dir = test::freshOutputDir("mesh_library_cli_scene");
  const fs::path meshes = meshFolder(dir), lib = dir / "lib";
  scene::Scene s;
  s.folder = (dir / "scene").string();
  s.files.log = (dir / "log").string();
  scene::saveScene(s);
  const std::string three = "align " + q(s.folder) +
                            " 3point --object drill --scene-points '0,0,0;1,0,0;0,1,0' --model-points '0,0,0;1,0,0;0,1,0'";
  expectError(three, {"no 'library'", "vklabel library use", "vklabel library init", "--library"});

  run("library init " + q(lib) + " --meshes " + q(meshes) + " --scale 0.001 --scene " + q(s.folder), 0);
  EXPECT_TRUE(fs::equivalent(scene::libraryPath(scene::loadScene(s.folder)), lib / "object_data.yaml"));

  run("library add " + q(dir / "other.yaml") + " drill " + q(meshes / "drill.obj") + " --scale 0.001", 0);
  const std::string out = run("library use " + q(s.folder) + " " + q(dir / "other.yaml"), 0);
  expectHas(out, "uses the library");
  EXPECT_TRUE(fs::equivalent(scene::libraryPath(scene::loadScene(s.folder)), dir / "other.yaml"));
  expectError("library use " + q(s.folder) + " " + q(dir / "none.yaml"), {"none.yaml: no such file"});
}

TEST(LibraryCli, FuseRecordsTheLibrary) {
  VKLABEL_REQUIRE_DATA(log, "7scenes-redkitchen-seq01");
  const fs::path dir = test::freshOutputDir("mesh_library_cli_fuse");
  run("library init " + q(dir / "lib") + " --meshes " + q(meshFolder(dir)) + " --scale 0.001", 0);
  const std::string fuse = "--device '" + test::testDevice() + "' fuse " + q(log) + " -o " +
                           q(dir / "scene") + " --frames 2 --downsample 4 --quiet --library ";
  expectError(fuse + q(dir / "nothing"), {"nothing: no such file"});
  EXPECT_FALSE(fs::exists(dir / "scene" / "trajectory.txt"));  // refused before fusing
  expectHas(run(fuse + q(dir / "lib"), 0), "scene.yaml: library");
  EXPECT_TRUE(fs::equivalent(scene::libraryPath(scene::loadScene((dir / "scene").string())),
                             dir / "lib" / "object_data.yaml"));
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The label job sees the library's scale: a millimetre copy of a mesh with `scale: 0.001` renders
// the same masks and BOP models_info as the metre copy, and without the key it is refused.
TEST(LibraryCli, RenderAppliesTheScale) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const fs::path dir = test::freshOutputDir("mesh_library_cli_render"), s = dir / "s";
  const std::string device = "--device '" + test::testDevice() + "' ";
  run(device + "synth " + q(s) + " --models " + q(models) +
          " --objects 003_cracker_box --frames 1 --width 64 --height 48 --no-noise", 0);
  const Mesh box = mesh::loadMesh((models / "003_cracker_box" / "textured.obj").string());
  mesh::writePly((dir / "box_m.ply").string(), box);
  mesh::writePly((dir / "box_mm.ply").string(), box, 1000.0);
  std::vector<ObjectInstance> objects = scene::loadObjects((s / "objects.yaml").string());
  ASSERT_EQ(objects.size(), 1u);
  const auto render = [&](const std::string& mesh, const std::string& scale, const std::string& out, int rc) {
    test::writeFile(s / "object_data.yaml", "003_cracker_box:\n  mesh: " + (dir / mesh).string() + "\n  label: " +
                                                std::to_string(objects[0].class_id) + "\n" + scale);
    objects[0].mesh_path = (dir / mesh).string();
    scene::saveObjects((s / "objects.yaml").string(), objects);
    return run(device + "render " + q(s) + " --format bop --out " + q(dir / out), rc);
  };
  render("box_m.ply", "", "metres", 0);
  render("box_mm.ply", "  scale: 0.001\n", "mm", 0);
  const std::string mask = "bop/train/000000/mask/000000_000000.png";
  ASSERT_TRUE(fs::exists(dir / "metres" / mask));
  EXPECT_EQ(readFile(dir / "metres" / mask), readFile(dir / "mm" / mask));
  const auto diameter = [&](const char* out) {
    const auto info = nlohmann::json::parse(readFile(dir / out / "bop/models/models_info.json"));
    return info.begin().value()["diameter"].get<double>();
  };
  EXPECT_GT(diameter("metres"), 100.0);  // millimetres in BOP
  EXPECT_NEAR(diameter("mm"), diameter("metres"), 1e-3);
  const std::string out = render("box_mm.ply", "", "refused", 1);
  expectHas(out, "object '003_cracker_box'");
  expectHas(out, "'scale: 0.001'");
}

}  // namespace
}  // namespace vklabel
