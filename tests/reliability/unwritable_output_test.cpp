// Issue #27: an output that cannot be written (a read-only folder, a path through a file) ended
// `fuse`, `mesh`, `render` and `dataset build` as "internal error" (a std::filesystem exception
// from creating the folder) instead of one line naming the path. A path through a file fails the
// same way as a read-only folder and needs no permissions that root would ignore.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/test_support.h"

namespace vklabel::test {
namespace {

namespace fs = std::filesystem;

void expectOneLineError(const std::string& what, const std::string& args, const std::string& path) {
  int rc = 0;
  const std::string out = runVklabel(args, &rc);
  EXPECT_EQ(rc, 1) << what << ": " << out;
  EXPECT_NE(out.find("vklabel: error: "), std::string::npos) << what << ": " << out;
  EXPECT_NE(out.find(path), std::string::npos) << what << " does not name " << path << ": " << out;
  EXPECT_EQ(out.find("internal error"), std::string::npos) << what << ": " << out;
}

TEST(UnwritableOutputs, AreOneLineErrorsNamingThePath) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const fs::path dir = freshOutputDir("reliability_unwritable");
  const std::string scene = (dir / "scene").string();
  int rc = 0;
  std::string out = runVklabel("synth '" + scene + "' --models '" + models.string() +
                           "' --objects 003_cracker_box --frames 3 --width 64 --height 48 --seed 1",
                       &rc);
  ASSERT_EQ(rc, 0) << out;
  out = runVklabel("fuse '" + scene + "/log' -o '" + scene + "' --quiet", &rc);
  ASSERT_EQ(rc, 0) << out;
  std::ofstream(dir / "a-file") << "not a folder\n";
  std::ofstream(dir / "manifest.yaml") << "scenes:\n  - path: scene\n    split: train\n";
  const std::string blocked = (dir / "a-file").string();

  expectOneLineError("fuse", "fuse '" + scene + "/log' -o '" + blocked + "/out' --quiet", blocked + "/out");
  expectOneLineError("mesh", "mesh '" + scene + "' --voxel 0.02 --quiet -o '" + blocked + "/mesh.ply'",
                     blocked + "/mesh.ply");
  expectOneLineError("render", "render '" + scene + "' --out '" + blocked + "/labels'", blocked + "/labels");
  expectOneLineError("dataset build",
                     "dataset build '" + (dir / "manifest.yaml").string() + "' --no-render -o '" + blocked + "/ds'",
                     blocked + "/ds");
}

}  // namespace
}  // namespace vklabel::test
