// The one YAML parse (core/io/yaml_file.h): file and line in every error, duplicate keys and keys
// that are not names refused at any depth (yaml-cpp keeps both and lookups see one: issue #27's "last wins" misread).
#include "core/io/yaml_file.h"

#include <gtest/gtest.h>

#include "core/io/camera_file.h"
#include "tests/io/io_test_util.h"

namespace vklabel::test {
namespace {

TEST(YamlFile, DuplicateKeysAreRefusedWithBothLines) {
  expectError([] { io::parseYaml("cam.yaml", "fx: 500\nfy: 500\nfx: 525\n"); },
              {"cam.yaml:3: duplicate key 'fx' (first at line 1)"});
  // Inside a list entry, as in objects.yaml.
  expectError([] { io::parseYaml("objects.yaml", "objects:\n  - name: a\n    class_id: 1\n    name: b\n"); },
              {"objects.yaml:4: duplicate key 'name' (first at line 2)"});
  // The same key in two entries is fine.
  const YAML::Node ok = io::parseYaml("objects.yaml", "objects:\n  - name: a\n  - name: b\n");
  EXPECT_EQ(ok["objects"][1]["name"].as<std::string>(), "b");
  expectError([] { io::parseYaml("bad.yaml", "a: [1, 2\n"); }, {"bad.yaml:", "YAML syntax error"});
}

TEST(YamlFile, KeysThatAreListsOrMappingsAreRefusedWithTheirLine) {
  expectError([] { io::parseYaml("cam.yaml", "fx: 500\n? [a, b]\n: 1\n"); },
              {"cam.yaml:2: a key that is a list or a mapping"});
  expectError([] { io::parseYaml("objects.yaml", "objects:\n  - ? {x: 1}\n    : 2\n"); },
              {"objects.yaml:2: a key that is a list or a mapping"});
}

TEST(YamlFile, CameraFilesUseIt) {
  const fs::path dir = freshOutputDir("io_yaml_camera");
  writeText(dir / "camera.yaml", "width: 640\nheight: 480\nfx: 525\nfy: 525\ncx: 320\ncy: 240\nfx: 600\n");
  expectError([&] { io::readCameraFile((dir / "camera.yaml").string()); },
              {"camera.yaml:7: duplicate key 'fx' (first at line 3)"});
}

}  // namespace
}  // namespace vklabel::test
