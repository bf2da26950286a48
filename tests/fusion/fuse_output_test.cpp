// The fuse job's outputs as one unit (issue #27, "fuse outputs are not one unit"): each finding
// has its test here: the four files are one generation (map.ply was written last, so a full disk
// or a kill left a new trajectory beside the old map), a broken scene.yaml is refused before the
// first frame (it was found after fusing, with trajectory.txt and map.ply already overwritten), an
// unreadable frame N saves frames before it (nothing was saved), SIGTERM saves and exits 1 (an
// interrupted fuse exited 0), and a first frame with no depth no longer loses every later frame.
// Kills at random instants are tools/kill_test.sh (tests/reliability).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/fusion/fuse_job.h"
#include "core/io/folder_writer.h"
#include "core/io/frame_source.h"
#include "core/io/generation.h"
#include "core/io/image_io.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "core/types/error.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace fs = std::filesystem;
using namespace vklabel;

namespace {

std::string readFile(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

struct Counting final : fusion::FuseObserver {
  bool frameDone(const fusion::FrameResult&, int, int) override { return ++seen, true; }
  int seen = 0;
};

// Frames 0..n-1 of the 7-Scenes log as a plain folder; `edit` may change each frame first.
fs::path plainLog(const std::string& name, int n, const std::function<void(Frame&)>& edit = {}) {
  const fs::path src = test::dataPath("7scenes-redkitchen-seq01");
  if (src.empty()) return {};
  const fs::path dir = test::freshOutputDir(name) / "log";
  auto log = io::openLog(src.string());
  io::FolderWriter out(dir.string(), log->camera());
  for (int i = 0; i < n; ++i) {
    Frame f = log->read(size_t(i));
    if (edit) edit(f);
    out.write(f);
  }
  out.close();
  return dir;
}

fusion::FuseJobOptions run(const fs::path& log, const fs::path& scene, int frames = -1) {
  fusion::FuseJobOptions o;
  o.log = log.string();
  o.scene = scene.string();
  o.frames = frames;
  o.downsample = 4;
  return o;
}

class FuseOutputs : public test::GpuTest {};

const char* kSceneFiles[] = {"trajectory.txt", "map.ply", "fusion_log.csv", "scene.yaml"};

}  // namespace

TEST_F(FuseOutputs, TheSceneFilesAreOneGenerationSwitchedInTogether) {
  const fs::path log = plainLog("fuse_unit", 6);
  if (log.empty()) GTEST_SKIP() << test::missingDataReason("7scenes-redkitchen-seq01");
  const fs::path scene = log.parent_path() / "scene";
  fusion::fuseLog(ctx(), run(log, scene, 3));
  const std::string old_map = readFile(scene / "map.ply");
  fusion::fuseLog(ctx(), run(log, scene));
  const std::vector<std::string> entries = io::generationEntries(scene.string());
  for (const char* f : kSceneFiles) {
    EXPECT_TRUE(std::find(entries.begin(), entries.end(), f) != entries.end()) << f;
    EXPECT_EQ(fs::read_symlink(scene / f).string(), std::string(".generations/current/") + f);
  }
  EXPECT_NE(readFile(scene / "map.ply"), old_map);
  EXPECT_EQ(io::readTumTrajectory((scene / "trajectory.txt").string()).size(), 6u);
  EXPECT_TRUE(fs::exists(scene / "scene.yaml.bak"));  // the previous scene.yaml, in the same generation
}

TEST_F(FuseOutputs, ABrokenSceneYamlIsRefusedBeforeTheFirstFrame) {
  const fs::path log = plainLog("fuse_broken_yaml", 4);
  if (log.empty()) GTEST_SKIP() << test::missingDataReason("7scenes-redkitchen-seq01");
  const fs::path scene = log.parent_path() / "scene";
  fusion::fuseLog(ctx(), run(log, scene, 2));
  const std::string trajectory = readFile(scene / "trajectory.txt"), map = readFile(scene / "map.ply");
  const std::string yaml = readFile(scene / "scene.yaml") + "unknown_key: 1\n";
  fs::remove(scene / "scene.yaml");
  std::ofstream(scene / "scene.yaml") << yaml;
  Counting observer;
  try {
    fusion::fuseLog(ctx(), run(log, scene), &observer);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene.yaml"), std::string::npos) << e.what();
  }
  EXPECT_EQ(observer.seen, 0);
  EXPECT_EQ(readFile(scene / "trajectory.txt"), trajectory);
  EXPECT_EQ(readFile(scene / "map.ply"), map);
}

TEST_F(FuseOutputs, AnUnreadableFrameSavesTheFramesBeforeItAndFails) {
  const fs::path log = plainLog("fuse_frame_error", 8);
  if (log.empty()) GTEST_SKIP() << test::missingDataReason("7scenes-redkitchen-seq01");
  io::writePngU16((log / "depth" / "000005.png").string(), ImageU16(64, 48, 1000));  // the wrong size
  const fs::path scene = log.parent_path() / "scene";
  try {
    fusion::fuseLog(ctx(), run(log, scene));
    ADD_FAILURE() << "expected an error at frame 5";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("000005.png"), std::string::npos) << msg;
    EXPECT_NE(msg.find("saved the 5 frames fused before it (log frames 0:5)"), std::string::npos) << msg;
  }
  EXPECT_EQ(io::readTumTrajectory((scene / "trajectory.txt").string()).size(), 5u);
  EXPECT_GT(fs::file_size(scene / "map.ply"), 0u);
  EXPECT_EQ(io::generationEntries(scene.string()).size(), 4u);  // the four files, one generation
}

TEST_F(FuseOutputs, AFirstFrameWithoutDepthStartsTheMapAtTheNextOne) {
  int index = 0;
  const fs::path log = plainLog("fuse_no_depth_first", 6, [&](Frame& f) {
    if (index++ < 2) std::fill(f.depth.data.begin(), f.depth.data.end(), 0.0f);
  });
  if (log.empty()) GTEST_SKIP() << test::missingDataReason("7scenes-redkitchen-seq01");
  const fs::path scene = log.parent_path() / "scene";
  const fusion::FuseResult r = fusion::fuseLog(ctx(), run(log, scene));
  EXPECT_EQ(r.first_frame, 2);
  EXPECT_EQ(r.frames, 4u);
  EXPECT_EQ(r.lost, 0);
  EXPECT_GT(r.surfels, 0u);
  const std::string csv = readFile(scene / "fusion_log.csv");
  EXPECT_NE(csv.find("0,0.000000,skipped"), std::string::npos) << csv;
  EXPECT_NE(csv.find("no depth to start the map"), std::string::npos) << csv;

  const fs::path none = plainLog("fuse_no_depth_at_all", 3, [](Frame& f) {
    std::fill(f.depth.data.begin(), f.depth.data.end(), 0.0f);
  });
  try {
    fusion::fuseLog(ctx(), run(none, none.parent_path() / "scene"));
    ADD_FAILURE() << "expected an error: no frame has depth";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has depth to start a map"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(none.parent_path() / "scene" / "trajectory.txt"));
}

TEST(FuseCli, SigtermSavesWhatWasFusedAndExitsNonZero) {
  VKLABEL_REQUIRE_DATA(log, "7scenes-redkitchen-seq01");
  const fs::path dir = test::freshOutputDir("fuse_sigterm");
  // SIGTERM once the progress line shows frame 20; the job stops after the frame in progress.
  std::ofstream(dir / "run.sh") << test::vklabelOnTestDevice() << " fuse '"
                                << log.string() << "' -o scene --downsample 4 2> err.txt &\n"
                                << "pid=$!\n"
                                   "for i in $(seq 600); do grep -q 'frame 20/' err.txt && break; sleep 0.1; done\n"
                                   "kill -TERM $pid\nwait $pid\necho \"exit $?\"\ncat err.txt\n";
  std::string out;
  test::runCommand("cd '" + dir.string() + "' && bash run.sh", &out);
  EXPECT_NE(out.find("exit 1"), std::string::npos) << out;
  EXPECT_NE(out.find("interrupted (SIGTERM)"), std::string::npos) << out;
  const size_t poses = io::readTumTrajectory((dir / "scene" / "trajectory.txt").string()).size();
  EXPECT_GE(poses, 20u);
  EXPECT_LT(poses, 1000u);
}

TEST(SceneInGenerations, AFileThatIsALinkIsRecordedByItsNameNotItsGeneration) {
  // `vklabel mesh` run twice recorded `mesh: .generations/g-000002/mesh.ply` (the link resolved),
  // a path the next generation removes.
  const fs::path dir = test::freshOutputDir("scene_link_names");
  scene::Scene s;
  s.folder = dir.string();
  s.files.log = (dir / "log").string();
  for (int run = 0; run < 2; ++run) {
    io::Generation g(dir.string());
    std::ofstream(g.path("mesh.ply")) << "ply " << run;
    s.files.mesh = (dir / "mesh.ply").string();
    scene::saveScene(s, g);
    g.commit();
  }
  EXPECT_TRUE(fs::is_symlink(dir / "mesh.ply"));
  EXPECT_EQ(scene::loadScene(dir.string()).files.mesh, "mesh.ply");
  EXPECT_NE(readFile(dir / "scene.yaml").find("mesh: mesh.ply\n"), std::string::npos) << readFile(dir / "scene.yaml");
}
