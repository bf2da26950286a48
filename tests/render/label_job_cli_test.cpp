// `vklabel render` as a user runs it: a synth scene, an export, a resume, and one-line errors.
#include <gtest/gtest.h>

#include "tests/support/label_scene.h"
#include "tests/support/test_support.h"

namespace vklabel::test {
namespace {


void expectOneLineError(const std::string& args, const std::string& part) {
  int rc = 0;
  const std::string out = runVklabel(args, &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_EQ(out.rfind("vklabel: error: ", 0), 0u) << out;
  EXPECT_EQ(out.find('\n'), out.size() - 1) << "not one line:\n" << out;
  EXPECT_NE(out.find(part), std::string::npos) << "'" << part << "' not in:\n" << out;
}

TEST(RenderCli, ExportsResumesAndRejectsBadInput) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const fs::path scene = freshOutputDir("export-cli") / "scene";
  int rc = 0;
  std::string out = runVklabel("synth '" + scene.string() + "' --models '" + models.string() +
                            "' --objects 003_cracker_box 005_tomato_soup_can 025_mug --frames 4 --width 160"
                            " --height 120",
                        &rc);
  ASSERT_EQ(rc, 0) << out;
  const std::string render = "render '" + scene.string() + "'";
  out = runVklabel(render + " --format bop,labelfusion --frames 0:3 --jobs 2", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("wrote 3 frames"), std::string::npos) << out;
  EXPECT_NE(out.find("(TUM RGB-D log, camera: "), std::string::npos) << "render names the log's format:\n" << out;
  EXPECT_NE(out.find("frames/s"), std::string::npos) << "progress on stderr:\n" << out;
  const fs::path labels = scene / "labels";
  EXPECT_EQ(readJsonFile(labels / "bop" / "train" / "000000" / "scene_gt.json").size(), 3u);
  EXPECT_TRUE(fs::exists(labels / "labelfusion" / "images" / "0000000003_labels.png"));
  EXPECT_FALSE(fs::exists(labels / "labelfusion" / "images" / "0000000004_labels.png"));
  EXPECT_FALSE(fs::exists(labels / "coco"));
  // Resume: the whole log now; the first three frames are already there.
  out = runVklabel(render + " --format bop,labelfusion --times", &rc);
  // --times: the CPU time by stage of the frame this run wrote, decode to file writes.
  EXPECT_NE(out.find("CPU ms/frame (thread CPU time summed over threads): decode log "), std::string::npos) << out;
  EXPECT_NE(out.find("mask PNGs "), std::string::npos) << out;
  EXPECT_NE(out.find("file writes "), std::string::npos) << out;
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("wrote 1 frames"), std::string::npos) << out;
  EXPECT_NE(out.find("(3 of 4 already complete)"), std::string::npos) << out;
  EXPECT_EQ(readJsonFile(labels / "bop" / "train" / "000000" / "scene_gt.json").size(), 4u);

  expectOneLineError(render + " --format yolo", "unknown format 'yolo'");
  expectOneLineError(render + " --frames 3:1", "empty range");
  expectOneLineError(render + " --frames 2:9", "outside the log's 4 frames");
  // A trajectory of the first three frames (`fuse --frames 3`): they render; the fourth is refused.
  std::string traj = readText(scene / "trajectory.txt");
  traj.erase(traj.rfind('\n', traj.size() - 2) + 1);
  std::ofstream(scene / "trajectory.txt") << traj;
  out = runVklabel(render + " --format bop", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("warning: " + (scene / "trajectory.txt").string() +
                     " has poses for frames 0:3 of the log's 4: rendering those"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("wrote 3 frames"), std::string::npos) << out;
  expectOneLineError(render + " --frames 2:4", "--frames 2:4: frame 3 has no pose in");

  // `fuse --start 1 --frames 2` makes a scene whose two frames render, by default and when asked.
  out = runVklabel("fuse '" + (scene / "log").string() + "' -o '" + scene.string() + "' --start 1 --frames 2 --quiet", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("fused 2 frames (frames 1:3 of the log's 4;"), std::string::npos) << out;
  EXPECT_NE(out.find("(TUM RGB-D log, camera: camera.yaml, 4 frames"), std::string::npos)
      << "fuse names the log's format and camera source:\n" << out;
  EXPECT_EQ(out.find("warning"), std::string::npos) << out;
  out = runVklabel(render + " --format bop --frames 1:3", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("wrote 2 frames"), std::string::npos) << out;
  out = runVklabel(render + " --format bop", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("(2 of 2 already complete)"), std::string::npos) << out;
  const auto gt = readJsonFile(labels / "bop" / "train" / "000000" / "scene_gt.json");
  EXPECT_TRUE(gt.size() == 2 && gt.contains("1") && gt.contains("2")) << gt.dump();
}

}  // namespace
}  // namespace vklabel::test
