// `vklabel batch` in local mode on three synthetic scenes: two workers at once, a killed task
// redone alone on the next run, status lines, and refused stages; and two devices (lavapipe
// listed twice), with a scene that fails on both.
#include <unistd.h>

#include <sstream>
#include <vector>

#include "core/batch/process.h"
#include "tests/dataset/cli_scenes.h"

namespace vklabel::test {
namespace {

TEST(BatchCli, LocalRunRedoesOnlyTheKilledTask) {
  const fs::path dir = cliScenes("batch-cli");
  if (dir.empty()) GTEST_SKIP() << missingDataReason("ycb-models");
  const std::string manifest = quoted(dir / "manifest.yaml");
  const fs::path state = dir / "manifest.batch";
  int rc = 0;
  std::string out = runVklabel("batch " + manifest + " --stages render,dataset --jobs 2", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("3 scenes run (0 failed), 0 done already; dataset built"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir / "dataset/val/000001/scene_gt.json"));
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(fs::exists(state / ("logs/scene-" + std::to_string(k) + ".log")));
  out = runVklabel("batch status " + manifest, &rc);
  EXPECT_NE(out.find("4 done, 0 failed, 0 running, 0 pending"), std::string::npos) << out;

  // What SIGKILL leaves of scene 1's task: its `running` marker with a process that is gone, no
  // .done for the stage, and the render's last frame unwritten.
  std::string pid_text;
  runCommand("sh -c 'echo $$'", &pid_text);  // a pid that has exited
  fs::remove(state / "markers/office/render.done");
  std::ofstream(state / "markers/office/running") << batch::hostName() << " " << std::stoi(pid_text) << " render\n";
  const fs::path frame = dir / "office/labels/bop/train/000000/rgb/000002.png";
  fs::remove(frame);
  out = runVklabel("batch status " + manifest, &rc);
  EXPECT_NE(out.find("office                   failed   render was killed"), std::string::npos) << out;
  EXPECT_NE(out.find("(log " + (state / "logs/scene-1.log").string() + ")"), std::string::npos) << out;

  const auto log0 = fs::file_size(state / "logs/scene-0.log");
  out = runVklabel("batch " + manifest + " --stages render,dataset --jobs 2", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("1 scenes run (0 failed), 2 done already; dataset built"), std::string::npos) << out;
  EXPECT_EQ(fs::file_size(state / "logs/scene-0.log"), log0) << "scene 0 ran again";
  EXPECT_NE(readText(state / "logs/scene-1.log").find("wrote 1 frames"), std::string::npos)
      << "scene 1's render did not redo exactly its missing frame:\n" << readText(state / "logs/scene-1.log");
  EXPECT_TRUE(fs::exists(frame));
  out = runVklabel("batch status " + manifest, &rc);
  EXPECT_NE(out.find("4 done, 0 failed, 0 running, 0 pending"), std::string::npos) << out;

  // A running task (this process) shows as running; nothing left to do is said so.
  std::ofstream(state / "markers/lab/running") << batch::hostName() << " " << ::getpid() << " render\n";
  out = runVklabel("batch status " + manifest, &rc);
  EXPECT_NE(out.find("lab                      running  render running on"), std::string::npos) << out;
  fs::remove(state / "markers/lab/running");
  out = runVklabel("batch " + manifest + " --stages render,dataset --slurm --dry-run", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("wrote " + (state / "slurm/dataset.sbatch").string()), std::string::npos) << out;
  EXPECT_EQ(out.find("scenes.sbatch"), std::string::npos) << "no scene has work left:\n" << out;

  out = runVklabel("batch " + manifest + " --stages fuse,render", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("manifest.yaml:3: scene 'kitchen': no 'log:' to fuse"), std::string::npos) << out;
}


// The lines of `out` that contain `what`.
std::vector<std::string> linesWith(const std::string& out, const std::string& what) {
  std::istringstream in(out);
  std::vector<std::string> got;
  for (std::string line; std::getline(in, line);)
    if (line.find(what) != std::string::npos) got.push_back(line);
  return got;
}

// Whether exactly one of two lines names the second device (labels end in " #2").
bool oneOnEach(const std::vector<std::string>& two, const std::string& second) {
  return two.size() == 2 && (two[0].find(second) != std::string::npos) != (two[1].find(second) != std::string::npos);
}

TEST(BatchCli, TwoDevicesShareTheScenesAndAFailedSceneTriesTheOther) {
  const fs::path dir = cliScenes("batch-cli-devices");
  if (dir.empty()) GTEST_SKIP() << missingDataReason("ycb-models");
  const std::string manifest = quoted(dir / "manifest.yaml");
  const fs::path objects = dir / "lab/objects.yaml";
  const std::string good_objects = readText(objects);
  std::ofstream(objects) << "objects: [this is not a list of objects\n";
  int rc = 0;
  const std::string run = "batch " + manifest + " --stages render,dataset --jobs 1 --devices llvmpipe,llvmpipe";
  std::string out = runVklabel(run, &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("vklabel batch: 1 worker on each of 2 devices (--devices llvmpipe,llvmpipe)"), std::string::npos)
      << out;
  // The first two scenes start at once, one per device; lab fails on one, then on the other.
  std::vector<std::string> first = linesWith(out, "kitchen started on ");
  for (const std::string& line : linesWith(out, "office started on ")) first.push_back(line);
  EXPECT_TRUE(oneOnEach(first, " #2 (log")) << out;
  EXPECT_TRUE(oneOnEach(linesWith(out, "lab failed on "), " #2 with status 1")) << out;
  EXPECT_EQ(linesWith(out, "lab started on ").size(), 2u) << out;
  EXPECT_EQ(linesWith(out, "lab started on 0:llvmpipe").size(), 2u) << out;
  EXPECT_EQ(linesWith(out, ", second try (log").size(), 1u) << out;
  EXPECT_EQ(linesWith(out, "; trying another device").size(), 1u) << out;
  EXPECT_NE(out.find("3 scenes run (1 failed, 1 retried on another device), 0 done already"), std::string::npos) << out;
  EXPECT_EQ(out.find("dataset built"), std::string::npos) << out;
  // The per-device summary: each ran one good scene and one try of lab.
  const auto rows = linesWith(out, "0:llvmpipe");
  int summary_rows = 0;
  for (const std::string& row : rows) {
    if (row.rfind("0:llvmpipe", 0) != 0) continue;  // a progress line, not a summary row
    std::istringstream cols(row.substr(row.find(')') + 1));
    std::string second;
    if (row.find(" #2") != std::string::npos) cols >> second;
    int done = -1, failed = -1, running = -1;
    double busy = -1;
    cols >> done >> failed >> running >> busy;
    EXPECT_EQ(done, 1) << row;
    EXPECT_EQ(failed, 1) << row;
    EXPECT_EQ(running, 0) << row;
    EXPECT_GT(busy, 0) << row;
    ++summary_rows;
  }
  EXPECT_EQ(summary_rows, 2) << out;
  out = runVklabel("batch status " + manifest, &rc);
  EXPECT_NE(out.find("lab                      failed   render failed with status 1 on device 0"), std::string::npos)
      << out;
  EXPECT_NE(out.find("device 0: 2 done, 1 failed, 0 running; "), std::string::npos) << out;

  std::ofstream(objects) << good_objects;
  out = runVklabel(run, &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("1 scenes run (0 failed), 2 done already; dataset built"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir / "dataset/test/000002/scene_gt.json"));
}

}  // namespace
}  // namespace vklabel::test
