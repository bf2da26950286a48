// `vklabel render` as a user runs it: a synth scene, an export, a resume, and one-line errors.
#include <gtest/gtest.h>

#include "tests/support/label_scene.h"
#include "tests/support/test_support.h"

namespace vklabel::test {
namespace {

std::string device() {
  const char* d = std::getenv("VKLABEL_TEST_DEVICE");
  return std::string(" --device '") + (d ? d : "llvmpipe") + "'";
}

std::string run(const std::string& args, int* rc) {
  std::string out;
  *rc = runCommand(vklabelBinary() + device() + " " + args, &out);
  return out;
}

void expectOneLineError(const std::string& args, const std::string& part) {
  int rc = 0;
  const std::string out = run(args, &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_EQ(out.rfind("vklabel: error: ", 0), 0u) << out;
  EXPECT_EQ(out.find('\n'), out.size() - 1) << "not one line:\n" << out;
  EXPECT_NE(out.find(part), std::string::npos) << "'" << part << "' not in:\n" << out;
}

TEST(RenderCli, ExportsResumesAndRejectsBadInput) {
  const fs::path models = dataPath("ycb-models");
  if (models.empty()) GTEST_SKIP() << "needs ../shared/data/ycb-models";
  const fs::path scene = freshOutputDir("export-cli") / "scene";
  int rc = 0;
  std::string out = run("synth '" + scene.string() + "' --models '" + models.string() +
                            "' --objects 003_cracker_box 005_tomato_soup_can 025_mug --frames 4 --width 160"
                            " --height 120",
                        &rc);
  ASSERT_EQ(rc, 0) << out;
  const std::string render = "render '" + scene.string() + "'";
  out = run(render + " --format bop,labelfusion --frames 0:3 --jobs 2", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("wrote 3 frames"), std::string::npos) << out;
  EXPECT_NE(out.find("frames/s"), std::string::npos) << "progress on stderr:\n" << out;
  const fs::path labels = scene / "labels";
  EXPECT_EQ(readJsonFile(labels / "bop" / "train" / "000000" / "scene_gt.json").size(), 3u);
  EXPECT_TRUE(fs::exists(labels / "labelfusion" / "images" / "0000000003_labels.png"));
  EXPECT_FALSE(fs::exists(labels / "labelfusion" / "images" / "0000000004_labels.png"));
  EXPECT_FALSE(fs::exists(labels / "coco"));
  // Resume: the whole log now; the first three frames are already there.
  out = run(render + " --format bop,labelfusion", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("wrote 1 frames"), std::string::npos) << out;
  EXPECT_NE(out.find("(3 of 4 already complete)"), std::string::npos) << out;
  EXPECT_EQ(readJsonFile(labels / "bop" / "train" / "000000" / "scene_gt.json").size(), 4u);

  expectOneLineError(render + " --format yolo", "unknown format 'yolo'");
  expectOneLineError(render + " --frames 3:1", "empty range");
  expectOneLineError(render + " --frames 2:9", "outside the log's 4 frames");
  // A trajectory that lost its last pose.
  std::string traj = readText(scene / "trajectory.txt");
  traj.erase(traj.rfind('\n', traj.size() - 2) + 1);
  std::ofstream(scene / "trajectory.txt") << traj;
  expectOneLineError(render, "trajectory.txt has 3 poses for 4 frames");
}

}  // namespace
}  // namespace vklabel::test
