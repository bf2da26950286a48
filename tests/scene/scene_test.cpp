// The scene folder's files (core/scene): round trips, and nothing misread or dropped (issue #27:
// objects without the top-level key were read as none and the next save emptied the file;
// unknown keys were accepted and then lost on save).
#include "core/scene/scene.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/io/files.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace vklabel::scene {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

std::string errorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

ObjectInstance oneObject(const fs::path& dir) {
  ObjectInstance o;
  o.object = "003_cracker_box";
  o.mesh_path = (dir / "meshes/box.obj").string();
  o.class_id = 2;
  o.instance_id = 1;
  o.T_world_object.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  return o;
}

TEST(SceneFiles, RoundTripAndABackupOfThePreviousVersion) {
  const fs::path dir = test::freshOutputDir("scene-roundtrip");
  Scene s;
  s.folder = dir.string();
  s.files.log = (dir / "log").string();
  s.T_world_table = Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1));
  saveScene(s);
  const Scene back = loadScene(dir.string());
  EXPECT_EQ(back.files.log, "log");
  ASSERT_TRUE(back.T_world_table);
  EXPECT_TRUE(back.T_world_table->isApprox(*s.T_world_table));

  const std::string objects = (dir / "objects.yaml").string();
  saveObjects(objects, {oneObject(dir)});
  const std::string first = io::readTextFile(objects);
  saveObjects(objects, {});
  EXPECT_EQ(io::readTextFile(objects + ".bak"), first) << "the previous objects file is kept";
  EXPECT_TRUE(loadObjects(objects).empty());
}

TEST(SceneFiles, UnknownKeysAreRefusedWithTheirLine) {
  const fs::path dir = test::freshOutputDir("scene-unknown");
  write(dir / "scene.yaml", "log: log\ntrajectory: trajectory.txt\nlibary: lib/object_data.yaml\n");
  const std::string scene = errorOf([&] { loadScene(dir.string()); });
  EXPECT_NE(scene.find("scene.yaml:3: unknown key 'libary' (known: log, camera"), std::string::npos) << scene;
  write(dir / "objects.yaml", "objects:\n  - object: a\n    mesh: a.obj\n    class_id: 1\n    instance_id: 1\n"
                              "    T_world_object: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]\n    colour: red\n");
  const std::string obj = errorOf([&] { loadObjects((dir / "objects.yaml").string()); });
  EXPECT_NE(obj.find("objects.yaml:7: unknown key 'colour'"), std::string::npos) << obj;
}

// tools/fuzz.sh's finding (fuzz_text_files): a YAML '? ' key holding a mapping reached the unknown-key
// check as yaml-cpp's "bad conversion", with no file.
TEST(SceneFiles, AKeyThatIsAMappingIsRefusedWithItsLine) {
  const fs::path dir = test::freshOutputDir("scene-complex-key");
  write(dir / "objects.yaml", "objects:\n  - object: box\n    mesh: box.obj\n    class_id: 1\n    instance_id: 1\n"
                              "?   T_world_object: V1,0,0,5\n    fit: {method: icp}\n");
  const std::string e = errorOf([&] { loadObjects((dir / "objects.yaml").string()); });
  EXPECT_NE(e.find("objects.yaml:6: a key that is a list or a mapping"), std::string::npos) << e;
}

TEST(SceneFiles, ObjectsWithoutTheTopLevelKeyAreRefusedNotReadAsNone) {
  const fs::path dir = test::freshOutputDir("scene-no-key");
  const std::string path = (dir / "objects.yaml").string();
  write(dir / "objects.yaml", "- object: a\n  mesh: a.obj\n  class_id: 1\n  instance_id: 1\n");
  const std::string e = errorOf([&] { loadObjects(path); });
  EXPECT_NE(e.find("objects.yaml: expected a top-level 'objects:' list"), std::string::npos) << e;
  write(dir / "objects.yaml", "");
  EXPECT_TRUE(loadObjects(path).empty()) << "an empty file is no objects";
  write(dir / "objects.yaml", "objects:\n");
  EXPECT_TRUE(loadObjects(path).empty());
}

}  // namespace
}  // namespace vklabel::scene
