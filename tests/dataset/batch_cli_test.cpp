// `vklabel batch` in local mode on three synthetic scenes: two workers at once, a killed task
// redone alone on the next run, status lines, and refused stages.
#include <unistd.h>

#include "core/batch/process.h"
#include "tests/dataset/cli_scenes.h"

namespace vklabel::test {
namespace {

TEST(BatchCli, LocalRunRedoesOnlyTheKilledTask) {
  const fs::path dir = cliScenes("batch-cli");
  if (dir.empty()) GTEST_SKIP() << "needs ../shared/data/ycb-models";
  const std::string manifest = quoted(dir / "manifest.yaml");
  const fs::path state = dir / "manifest.batch";
  int rc = 0;
  std::string out = vklabel("batch " + manifest + " --stages render,dataset --jobs 2", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("3 scenes run (0 failed), 0 done already; dataset built"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir / "dataset/val/000001/scene_gt.json"));
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(fs::exists(state / ("logs/scene-" + std::to_string(k) + ".log")));
  out = vklabel("batch status " + manifest, &rc);
  EXPECT_NE(out.find("4 done, 0 failed, 0 running, 0 pending"), std::string::npos) << out;

  // What SIGKILL leaves of scene 1's task: its `running` marker with a process that is gone, no
  // .done for the stage, and the render's last frame unwritten.
  std::string pid_text;
  runCommand("sh -c 'echo $$'", &pid_text);  // a pid that has exited
  fs::remove(state / "markers/office/render.done");
  std::ofstream(state / "markers/office/running") << batch::hostName() << " " << std::stoi(pid_text) << " render\n";
  const fs::path frame = dir / "office/labels/bop/train/000000/rgb/000002.png";
  fs::remove(frame);
  out = vklabel("batch status " + manifest, &rc);
  EXPECT_NE(out.find("office                   failed   render was killed"), std::string::npos) << out;
  EXPECT_NE(out.find("(log " + (state / "logs/scene-1.log").string() + ")"), std::string::npos) << out;

  const auto log0 = fs::file_size(state / "logs/scene-0.log");
  out = vklabel("batch " + manifest + " --stages render,dataset --jobs 2", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("1 scenes run (0 failed), 2 done already; dataset built"), std::string::npos) << out;
  EXPECT_EQ(fs::file_size(state / "logs/scene-0.log"), log0) << "scene 0 ran again";
  EXPECT_NE(readText(state / "logs/scene-1.log").find("wrote 1 frames"), std::string::npos)
      << "scene 1's render did not redo exactly its missing frame:\n" << readText(state / "logs/scene-1.log");
  EXPECT_TRUE(fs::exists(frame));
  out = vklabel("batch status " + manifest, &rc);
  EXPECT_NE(out.find("4 done, 0 failed, 0 running, 0 pending"), std::string::npos) << out;

  // A running task (this process) shows as running; nothing left to do is said so.
  std::ofstream(state / "markers/lab/running") << batch::hostName() << " " << ::getpid() << " render\n";
  out = vklabel("batch status " + manifest, &rc);
  EXPECT_NE(out.find("lab                      running  render running on"), std::string::npos) << out;
  fs::remove(state / "markers/lab/running");
  out = vklabel("batch " + manifest + " --stages render,dataset --slurm --dry-run", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("wrote " + (state / "slurm/dataset.sbatch").string()), std::string::npos) << out;
  EXPECT_EQ(out.find("scenes.sbatch"), std::string::npos) << "no scene has work left:\n" << out;

  out = vklabel("batch " + manifest + " --stages fuse,render", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("manifest.yaml:3: scene 'kitchen': no 'log:' to fuse"), std::string::npos) << out;
}

}  // namespace
}  // namespace vklabel::test
