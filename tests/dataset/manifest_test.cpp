// The manifest: paths resolved against its folder, defaults, and errors that name the line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/dataset/manifest.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace vklabel::dataset {
namespace {

namespace fs = std::filesystem;

std::string write(const fs::path& dir, const std::string& text) {
  const fs::path p = dir / "manifest.yaml";
  std::ofstream(p) << text;
  return p.string();
}

std::string errorOf(const std::string& path) {
  try {
    loadManifest(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Manifest, ResolvesPathsAndDefaults) {
  const fs::path dir = test::freshOutputDir("manifest_defaults");
  const Manifest m = loadManifest(write(dir,
                                        "output: out/ds\n"
                                        "scenes:\n"
                                        "  - path: scenes/a/\n"
                                        "    split: train\n"
                                        "  - {path: /abs/b, split: test, name: bee, log: logs/b.klg}\n"));
  ASSERT_EQ(m.scenes.size(), 2u);
  EXPECT_EQ(m.output, (dir / "out/ds").string());
  EXPECT_EQ(m.scenes[0].path, (dir / "scenes/a").string());
  EXPECT_EQ(m.scenes[0].name, "a");
  EXPECT_EQ(m.scenes[0].line, 3);
  EXPECT_TRUE(m.scenes[0].log.empty());
  EXPECT_EQ(m.scenes[1].path, "/abs/b");
  EXPECT_EQ(m.scenes[1].name, "bee");
  EXPECT_EQ(m.scenes[1].log, (dir / "logs/b.klg").string());
  EXPECT_EQ(m.scenes[1].split, "test");
}

TEST(Manifest, ErrorsNameTheLine) {
  const fs::path dir = test::freshOutputDir("manifest_errors");
  std::string e = errorOf(write(dir, "scenes:\n  - path: a\n    split: train\n  - path: b\n    split: training\n"));
  EXPECT_NE(e.find("manifest.yaml:5: unknown split 'training' (known: train, val, test)"), std::string::npos) << e;
  e = errorOf(write(dir, "scenes:\n  - path: a\n    split: train\n  - path: x/a\n    split: val\n"));
  EXPECT_NE(e.find("manifest.yaml:4: scene name 'a' is already used at"), std::string::npos) << e;
  EXPECT_NE(e.find("manifest.yaml:2"), std::string::npos) << e;
  e = errorOf(write(dir, "scenes:\n  - path: a\n    split: train\n    frames: 3\n"));
  EXPECT_NE(e.find("manifest.yaml:4: unknown key 'frames'"), std::string::npos) << e;
  e = errorOf(write(dir, "scenes:\n  - split: train\n"));
  EXPECT_NE(e.find("manifest.yaml:2: scene without 'path'"), std::string::npos) << e;
  e = errorOf(write(dir, "scenes:\n  - path: a\n"));
  EXPECT_NE(e.find("manifest.yaml:2: scene '" + (dir / "a").string() + "' without 'split'"), std::string::npos) << e;
  e = errorOf(write(dir, "scene:\n  - path: a\n"));
  EXPECT_NE(e.find("manifest.yaml:1: unknown key 'scene'"), std::string::npos) << e;
  e = errorOf(write(dir, "scenes:\n  - path: a\n    split: train\n  - path: a\n    split: test\n    name: other\n"));
  EXPECT_NE(e.find("manifest.yaml:4: scene folder " + (dir / "a").string() + " is already listed at"), std::string::npos)
      << e;
  e = errorOf(write(dir, "scenes: [\n"));
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
  // The one YAML parse (io::parseYaml): a key given twice, a key that is a mapping.
  e = errorOf(write(dir, "scenes:\n  - path: a\n    split: train\n    path: b\n"));
  EXPECT_NE(e.find("manifest.yaml:4: duplicate key 'path' (first at line 2)"), std::string::npos) << e;
  e = errorOf(write(dir, "scenes:\n  - path: a\n    split: train\n? {x: 1}\n: 2\n"));
  EXPECT_NE(e.find("manifest.yaml:4: a key that is a list or a mapping"), std::string::npos) << e;
  e = errorOf((dir / "missing.yaml").string());
  EXPECT_NE(e.find("missing.yaml: manifest not found"), std::string::npos) << e;
}

}  // namespace
}  // namespace vklabel::dataset
