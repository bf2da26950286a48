// The scan window of `vklabel scan` under Xvfb on lavapipe, driven by a replay: fusion held at a
// log frame (`frame N`) so that the screenshot shows exactly that state, compared with a golden
// PNG (tests/gui/golden/scan.png, at half resolution; approve with VKLABEL_UPDATE_GOLDEN=1); the
// scene folder is complete when the window stops and opens in vklabel-annotate; the reset key
// starts a new map.
#include <gtest/gtest.h>

#include <fstream>

#include "core/io/image_io.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "tests/gui/golden_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

ImageRgb8 halfSize(const ImageRgb8& img) {
  ImageRgb8 out(img.width / 2, img.height / 2, 0);
  for (int v = 0; v < out.height; ++v)
    for (int u = 0; u < out.width; ++u)
      for (int c = 0; c < 3; ++c) {
        int s = 0;
        for (int dv = 0; dv < 2; ++dv)
          for (int du = 0; du < 2; ++du) s += img.at(2 * u + du, 2 * v + dv, c);
        out.at(u, v, c) = uint8_t((s + 2) / 4);
      }
  return out;
}

std::vector<std::string> csvFrames(const fs::path& csv) {
  std::ifstream in(csv);
  std::vector<std::string> frames;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) frames.push_back(line.substr(0, line.find(',')));
  return frames;
}

class ScanWindow : public ::testing::Test {
 protected:
  void SetUp() override {
    xvfb_ = test::xvfbRun();
    if (xvfb_.empty()) {
      if (const char* ci = std::getenv("CI"); ci && *ci) FAIL() << "CI needs xvfb-run (Debian packages xvfb, xauth)";
      GTEST_SKIP() << "needs xvfb-run (Debian packages xvfb, xauth)";
    }
    VKLABEL_REQUIRE_DATA(kitchen, "7scenes-redkitchen-seq01");
    log_ = kitchen;
  }

  // `vklabel scan` of the log's first 20 frames at 160x120 in a 960x600 window, with the replay
  // and a one-object library (which vklabel-annotate needs).
  int scan(const std::string& name, const std::string& events, std::string* out) {
    dir_ = test::freshOutputDir("scan_window_" + name);
    fs::create_directories(dir_ / "meshes");
    {
      std::ofstream(dir_ / "meshes" / "tetra.obj") << "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\n"
                                                       "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    }
    const std::string lib = (dir_ / "lib").string();
    if (test::runCommand(test::vklabelBinary() + " library init " + lib + " --meshes " + (dir_ / "meshes").string(), out))
      return -1;
    { std::ofstream(dir_ / "events.txt") << "size 960 600\n" << events; }
    const std::string cmd = xvfb_ + " -a -s \"-screen 0 960x600x24\" " + test::vklabelOnTestDevice() + " --validation scan " + log_.string() + " -o " + (dir_ / "scene").string() +
                             " --frames 20 --downsample 4 --library " + lib + " --replay " + (dir_ / "events.txt").string() +
                            " --screenshot-dir " + (dir_ / "shots").string();
    const int rc = test::runCommand(cmd, out);
    { std::ofstream(dir_ / "log.txt") << *out; }
    return rc;
  }

  std::string xvfb_;
  fs::path log_, dir_;
};

TEST_F(ScanWindow, ShowsTheMapAtAFrameAndLeavesACompleteScene) {
  std::string out;
  ASSERT_EQ(scan("golden", "frame 14\nscreenshot scan\nquit\n", &out), 0) << out;
  const ImageRgb8 shot = io::readPngRgb8((dir_ / "shots" / "scan.png").string());
  ASSERT_EQ(shot.width, 960);
  test::expectGolden(halfSize(shot), "scan", 24, 0.01);

  // Stopped after frame 14: frames 0..14 fused, every file of the scene written.
  const fs::path scene = dir_ / "scene";
  for (const char* file : {"trajectory.txt", "map.ply", "fusion_log.csv", "scene.yaml"})
    EXPECT_TRUE(fs::exists(scene / file)) << file;
  EXPECT_EQ(io::readTumTrajectory((scene / "trajectory.txt").string()).size(), 15u);
  const scene::Scene s = scene::loadScene(scene.string());
  EXPECT_TRUE(fs::equivalent(s.path(s.files.log), log_)) << s.files.log;

  // The annotator opens it (a replay that only waits).
  { std::ofstream(dir_ / "annotate.txt") << "size 960 600\nwait 2\nquit\n"; }
  const std::string cmd = xvfb_ + " -a " + VKLABEL_ANNOTATE_BINARY + " " + scene.string() + " --replay " +
                          (dir_ / "annotate.txt").string() + " --device '" + test::testDevice() + "'";
  std::string annotate_out;
  EXPECT_EQ(test::runCommand(cmd, &annotate_out), 0) << annotate_out;
}

TEST_F(ScanWindow, ResetStartsANewMapFromTheNextFrame) {
  std::string out;
  ASSERT_EQ(scan("reset", "frame 5\nkey R\nframe 12\nquit\n", &out), 0) << out;
  // The reset is read before frame 6: the scene holds frames 6..12, the first of them a new map.
  const std::vector<std::string> frames = csvFrames(dir_ / "scene" / "fusion_log.csv");
  ASSERT_EQ(frames.size(), 7u) << out;
  EXPECT_EQ(frames.front(), "6");
  EXPECT_EQ(frames.back(), "12");
  EXPECT_EQ(io::readTumTrajectory((dir_ / "scene" / "trajectory.txt").string()).size(), 7u);
}

TEST_F(ScanWindow, ARejectedReplayEventIsNamed) {
  std::string out;
  EXPECT_NE(scan("bad-event", "click 10 10\n", &out), 0);
  EXPECT_NE(out.find("'click' is not a scan window event"), std::string::npos) << out;
}

}  // namespace
}  // namespace vklabel
