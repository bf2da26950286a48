// fuseLog, the library job behind `vklabel fuse`: it writes what the command writes (the same
// trajectory and map byte for byte, the same per-frame log but for its wall times, a scene.yaml
// naming the log and the trajectory), and its observer sees every frame and can stop it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/fusion/fuse_job.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace fs = std::filesystem;
using namespace vklabel;

namespace {

std::string readFile(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// fusion_log.csv without its wall-time columns (ms_preprocess .. ms_loop, loop_ms), which differ
// from run to run.
std::vector<std::string> csvWithoutTimes(const fs::path& path) {
  std::vector<std::string> rows;
  std::istringstream in(readFile(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    std::string kept;
    for (size_t i = 0; i < cells.size(); ++i)
      if (!((i >= 11 && i <= 15) || i == 21)) kept += cells[i] + ",";
    rows.push_back(kept);
  }
  return rows;
}

// Counts frames and stops after `stop_after` of them (0: never).
struct CountingObserver final : fusion::FuseObserver {
  explicit CountingObserver(int stop) : stop_after(stop) {}
  void started(size_t frames, const Intrinsics& K) override {
    log_frames = frames;
    width = K.width;
  }
  bool frameDone(const fusion::FrameResult&, int done, int total) override {
    EXPECT_EQ(done, ++seen);
    last_total = total;
    return stop_after == 0 || done < stop_after;
  }
  int stop_after, seen = 0, last_total = 0, width = 0;
  size_t log_frames = 0;
};

// Frames 10-15 of the log at 160x120, as the CLI call below fuses them.
fusion::FuseJobOptions shortRun(const fs::path& log, const fs::path& scene) {
  fusion::FuseJobOptions o;
  o.log = log.string();
  o.scene = scene.string();
  o.start = 10;
  o.frames = 6;
  o.downsample = 4;
  return o;
}

class FuseJobTest : public test::GpuTest {};

}  // namespace

TEST_F(FuseJobTest, WritesWhatTheCommandWrites) {
  VKLABEL_REQUIRE_DATA(log, "7scenes-redkitchen-seq01");
  const fs::path job_dir = test::freshOutputDir("fuse_job"), cli_dir = test::freshOutputDir("fuse_job_cli");
  CountingObserver observer(0);
  const fusion::FuseResult r = fusion::fuseLog(ctx(), shortRun(log, job_dir), &observer);
  EXPECT_EQ(r.frames, 6u);
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(r.K.width, 160);
  EXPECT_EQ(observer.seen, 6);
  EXPECT_EQ(observer.last_total, 6);
  EXPECT_EQ(observer.width, 160);
  EXPECT_GT(observer.log_frames, 16u);
  EXPECT_GT(r.surfels, 0u);

  const std::string cmd = test::vklabelOnTestDevice() + " fuse '" +
                          log.string() + "' -o '" + cli_dir.string() + "' --start 10 --frames 6 --downsample 4 --quiet";
  std::string out;
  ASSERT_EQ(test::runCommand(cmd, &out), 0) << out;
  for (const char* file : {"trajectory.txt", "map.ply"}) {
    const std::string job = readFile(job_dir / file), cli = readFile(cli_dir / file);
    EXPECT_FALSE(job.empty()) << file;
    EXPECT_TRUE(job == cli) << file << " differs between fuseLog and `vklabel fuse`";
  }
  const auto job_csv = csvWithoutTimes(job_dir / "fusion_log.csv");
  EXPECT_EQ(job_csv.size(), 7u);  // the header and a row per frame
  EXPECT_EQ(job_csv, csvWithoutTimes(cli_dir / "fusion_log.csv"));
  const scene::Scene job_scene = scene::loadScene(job_dir.string()), cli_scene = scene::loadScene(cli_dir.string());
  EXPECT_TRUE(fs::equivalent(job_scene.path(job_scene.files.log), log)) << job_scene.files.log;
  EXPECT_EQ(job_scene.files.log, cli_scene.files.log);
  EXPECT_EQ(job_scene.files.trajectory, "trajectory.txt");
  EXPECT_EQ(io::readTumTrajectory((job_dir / "trajectory.txt").string()).size(), 6u);
}

TEST_F(FuseJobTest, ObserverStopsTheJobWhichSavesWhatWasFused) {
  VKLABEL_REQUIRE_DATA(log, "7scenes-redkitchen-seq01");
  const fs::path dir = test::freshOutputDir("fuse_job_stopped");
  CountingObserver observer(2);
  const fusion::FuseResult r = fusion::fuseLog(ctx(), shortRun(log, dir), &observer);
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.frames, 2u);
  EXPECT_EQ(observer.seen, 2);
  EXPECT_EQ(io::readTumTrajectory((dir / "trajectory.txt").string()).size(), 2u);
  EXPECT_EQ(csvWithoutTimes(dir / "fusion_log.csv").size(), 3u);
  EXPECT_TRUE(fs::exists(dir / "map.ply"));
}
