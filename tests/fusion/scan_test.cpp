// `vklabel scan`: with no frame skipped it writes what `vklabel fuse` writes (the trajectory and
// map byte for byte, the per-frame log but for wall times); replayed in real time, a rate fusion
// keeps up with skips < 5 % of the frames, while at 30 Hz on lavapipe the skipped frames are
// reported (fusion_log.csv, counts), the map stays one map, the recorder sink still gets every
// frame, and skipped frames get poses interpolated between their fused neighbours. A device that
// fails mid-stream leaves the scene fused so far and its one error; a source that is not a log
// is refused naming the missing OpenNI2 support.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

#include "core/capture/log_replay.h"
#include "core/fusion/fuse_job.h"
#include "core/io/trajectory_io.h"
#include "core/types/error.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

std::string readFile(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// fusion_log.csv as cells per row, without the header.
std::vector<std::vector<std::string>> csvRows(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(readFile(path));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// Without the wall-time columns (ms_preprocess .. ms_loop, loop_ms).
std::vector<std::string> withoutTimes(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::string> out;
  for (const auto& cells : rows) {
    std::string kept;
    for (size_t i = 0; i < cells.size(); ++i)
      if (!((i >= 11 && i <= 15) || i == 21)) kept += cells[i] + ",";
    out.push_back(kept);
  }
  return out;
}

// The recorder's place: counts what reaches it (on the capture thread).
struct CountingSink final : capture::FrameSink {
  std::mutex mutex;
  std::vector<int> indices;
  void push(const capture::StreamFrame& f) override {
    std::lock_guard lock(mutex);
    indices.push_back(f.frame.index);
  }
};

// When each frame was done, to measure how fast this machine fuses.
struct Timing final : fusion::FuseObserver {
  std::vector<std::chrono::steady_clock::time_point> done;
  bool frameDone(const fusion::FrameResult&, int, int) override {
    done.push_back(std::chrono::steady_clock::now());
    return true;
  }
};

// A device that fails after `good` frames, as a sensor that is unplugged.
class FailingStream final : public capture::FrameStream {
 public:
  FailingStream(std::unique_ptr<io::FrameSource> log, int good) : inner_(std::move(log), {}), good_(good) {}
  std::string describe() const override { return "test sensor"; }
  const CameraModel& camera() const override { return inner_.camera(); }
  void attach(capture::FrameSink* sink) override { inner_.attach(sink); }
  std::optional<capture::StreamFrame> next() override {
    VKL_CHECK(taken_++ < good_) << "test sensor: disconnected";
    return inner_.next();
  }
  void stop() override { inner_.stop(); }
  capture::StreamStats stats() const override { return inner_.stats(); }

 private:
  capture::LogReplay inner_;
  int good_, taken_ = 0;
};

class ScanTest : public test::GpuTest {
 protected:
  void SetUp() override {
    VKLABEL_REQUIRE_DATA(kitchen, "7scenes-redkitchen-seq01");
    log_ = kitchen;
  }
  fusion::FuseResult scan(const capture::LogReplayOptions& replay, const fs::path& scene, int downsample,
                          fusion::FuseObserver* observer, capture::FrameSink* sink) {
    capture::LogReplay stream(io::openLog(log_.string()), replay);
    return fusion::fuseStream(ctx(), stream, {.log = log_.string(), .scene = scene.string(), .downsample = downsample},
                              observer, sink);
  }
  fs::path log_;
};

TEST_F(ScanTest, WithoutSkipsScanWritesWhatFuseWrites) {
  const fs::path scan_dir = test::freshOutputDir("scan_cli"), fuse_dir = test::freshOutputDir("scan_cli_fuse");
  const std::string common = test::vklabelOnTestDevice() + " ";
  const std::string range = " --start 10 --frames 8 --downsample 4";
  std::string out;
  ASSERT_EQ(test::runCommand(common + "scan '" + log_.string() + "' -o '" + scan_dir.string() + "' --headless" + range, &out), 0)
      << out;
  EXPECT_NE(out.find("frame=17 "), std::string::npos) << "a status line for the last frame:\n" << out;
  EXPECT_NE(out.find("skipped=0 dropped=0"), std::string::npos) << out;
  ASSERT_EQ(test::runCommand(common + "fuse '" + log_.string() + "' -o '" + fuse_dir.string() + "' --quiet" + range, &out), 0)
      << out;
  for (const char* file : {"trajectory.txt", "map.ply"}) {
    const std::string scanned = readFile(scan_dir / file), fused = readFile(fuse_dir / file);
    EXPECT_FALSE(scanned.empty()) << file;
    EXPECT_TRUE(scanned == fused) << file << " differs between `vklabel scan` and `vklabel fuse`";
  }
  EXPECT_EQ(withoutTimes(csvRows(scan_dir / "fusion_log.csv")), withoutTimes(csvRows(fuse_dir / "fusion_log.csv")));
  EXPECT_TRUE(fs::exists(scan_dir / "scene.yaml"));
}

TEST_F(ScanTest, AFailingDeviceLeavesTheSceneSoFarAndItsError) {
  const fs::path dir = test::freshOutputDir("scan_device_failure");
  FailingStream stream(io::openLog(log_.string()), 4);
  try {
    fusion::fuseStream(ctx(), stream, {.log = log_.string(), .scene = dir.string(), .downsample = 4});
    FAIL() << "expected the device's error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("test sensor: disconnected"), std::string::npos) << e.what();
  }
  EXPECT_EQ(io::readTumTrajectory((dir / "trajectory.txt").string()).size(), 4u);
  EXPECT_EQ(csvRows(dir / "fusion_log.csv").size(), 4u);
  EXPECT_TRUE(fs::exists(dir / "map.ply"));
  EXPECT_TRUE(fs::exists(dir / "scene.yaml"));
}

TEST_F(ScanTest, ASourceThatIsNoLogIsASensorThatMustOpen) {
  const std::string common = test::vklabelOnTestDevice() + " scan ";
  const fs::path dir = test::freshOutputDir("scan_bad_source");
  std::string out;
  EXPECT_EQ(test::runCommand(common + "1d27/0601@1/5 -o '" + dir.string() + "' --headless", &out), 1);
  EXPECT_NE(out.find("'1d27/0601@1/5' is not a log on disk, so it names a sensor, and the sensor did not open"),
            std::string::npos) << out;
  EXPECT_NE(out.find("vklabel devices --sensors"), std::string::npos) << out;
  EXPECT_EQ(test::runCommand(common + "'" + log_.string() + "' -o '" + dir.string() + "' --headless --rate 10", &out), 1);
  EXPECT_NE(out.find("--rate 10 paces a real-time replay: add --realtime"), std::string::npos) << out;
  EXPECT_NE(test::runCommand(common + "'" + log_.string() + "' -o '" + dir.string() + "' --headless --present copy", &out), 0);
  EXPECT_NE(out.find("--headless excludes --present"), std::string::npos) << out;
}

TEST_F(ScanTest, ARealtimeReplayFusionKeepsUpWithSkipsUnder5Percent) {
  // The acceptance rate is 10 Hz at --downsample 2; a machine too slow for it (a loaded lavapipe)
  // is tested at half the rate it fuses at, which is the same claim: no skips but for hiccups.
  Timing timing;
  scan({.first = 0, .end = 8}, test::freshOutputDir("scan_speed"), 2, &timing, nullptr);
  std::vector<double> periods;
  for (size_t i = 2; i < timing.done.size(); ++i)  // the first frames warm the engine up
    periods.push_back(std::chrono::duration<double>(timing.done[i] - timing.done[i - 1]).count());
  std::sort(periods.begin(), periods.end());
  const double fusion_hz = 1.0 / periods[periods.size() / 2];
  const double rate = std::min(10.0, 0.5 * fusion_hz);
  std::printf("fusion at 320x240: %.1f frames/s here; replaying at %.2f Hz%s\n", fusion_hz, rate,
              rate < 10 ? " (10 Hz needs 20 frames/s: below the acceptance rate)" : "");
  const fs::path dir = test::freshOutputDir("scan_realtime_kept_up");
  const int n = 24;  // < 5 %: at most 1 skipped
  const fusion::FuseResult r = scan({.first = 0, .end = n, .realtime = true, .rate_hz = rate}, dir, 2, nullptr, nullptr);
  EXPECT_EQ(r.stream.received, uint64_t(n));
  EXPECT_LT(double(r.skipped), 0.05 * n) << r.skipped << " of " << n << " frames skipped at " << rate << " Hz";
  EXPECT_EQ(r.lost, 0);
}

TEST_F(ScanTest, At30HzSkipsAreReportedTheMapStaysOneAndTheSinkGetsEveryFrame) {
  const fs::path dir = test::freshOutputDir("scan_realtime_30hz");
  CountingSink sink;
  const int n = 45;
  const fusion::FuseResult r = scan({.first = 0, .end = size_t(n), .realtime = true}, dir, 2, nullptr, &sink);
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[size_t(i)] = i;
  EXPECT_EQ(sink.indices, all) << "the recorder's sink misses frames";
  EXPECT_EQ(r.stream.received, uint64_t(n));
  const auto rows = csvRows(dir / "fusion_log.csv");
  ASSERT_EQ(rows.size(), size_t(n)) << "a row per delivered frame";
  size_t skipped = 0, first = 0, lost = 0;
  for (const auto& row : rows) {
    skipped += row[2] == "skipped";
    first += row[2] == "first";
    lost += row[2] == "lost";
  }
  EXPECT_GT(r.skipped, 0u) << "lavapipe does not fuse 320x240 at 30 Hz: frames must be skipped";
  EXPECT_EQ(skipped, r.skipped);
  EXPECT_EQ(r.stream.skipped, r.skipped) << "the stream's count and the job's agree";
  EXPECT_EQ(first, 1u) << "one map: no frame after a skip started another";
  EXPECT_EQ(lost, 0u) << "frames after skips still track";
  EXPECT_EQ(rows.front()[0], "0");
  EXPECT_EQ(rows.back()[0], std::to_string(n - 1)) << "the newest frame is fused at the end";

  // Every frame has a pose (render renders the range); a skipped one lies between its neighbours.
  const Trajectory traj = io::readTumTrajectory((dir / "trajectory.txt").string());
  ASSERT_EQ(traj.size(), size_t(n));
  for (size_t i = 1; i + 1 < rows.size(); ++i) {
    if (rows[i][2] != "skipped") continue;
    size_t a = i, b = i;
    while (rows[a][2] == "skipped") --a;
    while (rows[b][2] == "skipped") ++b;
    const Eigen::Vector3d pa = traj.poses[a].T_world_camera.translation(), pb = traj.poses[b].T_world_camera.translation();
    const Eigen::Vector3d p = traj.poses[i].T_world_camera.translation();
    EXPECT_LT((p - pa).norm() + (pb - p).norm() - (pb - pa).norm(), 1e-6) << "frame " << i << " is off the segment";
  }
}

}  // namespace
}  // namespace vklabel
