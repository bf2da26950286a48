// Issue #27: a 1e6 x 1e6 camera (the largest a camera file may declare) ended `render` with an
// error about a render target, or std::bad_alloc, without naming the log or its camera file.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/test_support.h"

namespace vklabel::test {
namespace {

namespace fs = std::filesystem;

TEST(OversizedCamera, RenderRefusesItNamingTheLogAndItsCamera) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const fs::path scene = freshOutputDir("reliability_oversized_camera") / "scene";
  int rc = 0;
  std::string out = runVklabel("synth '" + scene.string() + "' --models '" + models.string() +
                           "' --objects 003_cracker_box --frames 2 --width 64 --height 48 --seed 1",
                       &rc);
  ASSERT_EQ(rc, 0) << out;
  const fs::path camera = scene / "log" / "camera.yaml";
  ASSERT_TRUE(fs::exists(camera));
  std::ofstream(camera) << "width: 1000000\nheight: 1000000\nfx: 50\nfy: 50\ncx: 32\ncy: 24\n"
                           "depth_units_per_metre: 5000\n";
  out = runVklabel("render '" + scene.string() + "'", &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("vklabel: error: "), std::string::npos) << out;
  EXPECT_NE(out.find("log: the camera (camera.yaml) is 1000000x1000000"), std::string::npos) << out;
  EXPECT_EQ(out.find("internal error"), std::string::npos) << out;
}

}  // namespace
}  // namespace vklabel::test
