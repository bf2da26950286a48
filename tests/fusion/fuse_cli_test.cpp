// `vklabel bench fuse --open3d`: the peer plumbing (frames written as a plain folder, the peer's
// ms/frame parsed, its trajectory scored, the ratio printed, its failure reported, the turns of
// --interleave), with a stub in place of Open3D so that the test needs no open3d wheel; and the
// device-speed yardstick bench fuse prints.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/test_support.h"
#include "tools/vklabel/bench/bench.h"

namespace fs = std::filesystem;
using namespace vklabel;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A stand-in for tools/bench_open3d.py with its command line and output: it checks the folder,
// prints a long line, reports `ms` per frame and returns the ground truth of its frames as its trajectory (ATE 0),
// or fails. With --step it takes turns as bench_open3d.py does (and gives up after a minute
// without a turn).
fs::path writeStubPeer(const fs::path& dir, const std::string& ms, int exit_code) {
  const fs::path stub = dir / "stub_peer.py";
  std::ofstream f(stub);
  f << "import os, select, sys\n"
       "folder, traj = sys.argv[1], sys.argv[sys.argv.index('--trajectory') + 1]\n"
       "assert sys.argv[sys.argv.index('--voxel') + 1] == '0.02'\n"
       "cam = open(os.path.join(folder, 'camera.yaml')).read()\n"
       "assert 'width: 160' in cam and 'depth_units_per_metre: 1000' in cam, cam\n"
       "depth = sorted(os.listdir(os.path.join(folder, 'depth')))\n"
       "stamps = [l for l in open(os.path.join(folder, 'timestamps.txt')) if not l.startswith('#')]\n"
       "print('stub peer: %d depth images, %d colour, %d timestamps' % (len(depth), "
       "len(os.listdir(os.path.join(folder, 'color'))), len(stamps)))\n"
       "ts = [float(t) for t in stamps]\n"
       "gt = [l for l in open(os.path.join(folder, 'groundtruth.txt')) if not l.startswith('#') and "
       "min(abs(float(l.split()[0]) - t) for t in ts) < 1e-6]\n"
       "open(traj, 'w').writelines(gt)\n"
       "step = int(sys.argv[sys.argv.index('--step') + 1]) if '--step' in sys.argv else 0\n"
       "n = len(depth)\n"
       "for i in range(n):\n"
       "  if step and i % step == 0:\n"
       "    if i: print('step: frames %d-%d: median "
    << ms << " ms' % (i - step, i - 1), flush=True)\n"
       "    print('step: waiting before frame %d' % i, flush=True)\n"
       "    if not select.select([sys.stdin], [], [], 60)[0] or not sys.stdin.readline(): sys.exit(5)\n"
       "if step: print('step: frames %d-%d: median "
    << ms << " ms' % ((n - 1) // step * step, n - 1))\n"
       "print('x' * 3000)\n"  // a line longer than any fixed buffer
       "print('open3d slam.Model per frame: median "
    << ms << " ms, p99 0 ms')\n"
       "sys.exit("
    << exit_code << ")\n";
  return stub;
}

}  // namespace

// The yardstick bench fuse and bench loop print: the same work timed over a run whose device
// slowed down halfway (a GPU clock falling from 1980 to 345 MHz stretches 0.17 ms to 0.43).
TEST(QuarterMedians, ComparesTheFirstAndTheLastQuarterOfARun) {
  std::vector<double> ms(40, 0.17);
  for (size_t i = 20; i < ms.size(); ++i) ms[i] = 0.43;
  ms[1] = 9.0;   // one slow frame in the first quarter moves no median
  ms[39] = 0.0;  // nor one fast frame in the last
  const cli::QuarterMedians q = cli::quarterMedians(ms);
  EXPECT_DOUBLE_EQ(q.first_ms, 0.17);
  EXPECT_DOUBLE_EQ(q.last_ms, 0.43);
  const cli::QuarterMedians steady = cli::quarterMedians(std::vector<double>(8, 0.2));
  EXPECT_DOUBLE_EQ(steady.first_ms, 0.2);
  EXPECT_DOUBLE_EQ(steady.last_ms, 0.2);
  const cli::QuarterMedians few = cli::quarterMedians(std::vector<double>(7, 0.2));  // too few to tell
  EXPECT_EQ(few.first_ms, 0.0);
  EXPECT_EQ(few.last_ms, 0.0);
}

TEST(BenchFuseCli, Open3dPeerRunsOnTheSameFramesAndIsScored) {
  VKLABEL_REQUIRE_DATA(log, "7scenes-redkitchen-seq01");
  const fs::path dir = test::freshOutputDir("bench_fuse_open3d");
  const std::string bench = test::vklabelBinary() + " bench fuse '" + log.string() +
                            "' --start 10 --frames 4 --downsample 4 --no-loop-closure --interleave 0 --open3d python3 "
                            "--open3d-voxel 0.02 --open3d-script ";
  std::string out;
  ASSERT_EQ(test::runCommand(bench + "'" + writeStubPeer(dir, "1000.0", 0).string() + "'", &out), 0) << out;
  EXPECT_TRUE(contains(out, "stub peer: 4 depth images, 4 colour, 4 timestamps")) << out;
  EXPECT_FALSE(contains(out, "--step")) << out;  // --interleave 0: the peer runs afterwards
  EXPECT_TRUE(contains(out, "  | " + std::string(3000, 'x') + "\n"));  // echoed whole, as one line
  EXPECT_TRUE(contains(out, "ATE (open3d slam.Model vs ground truth, 4 poses): RMSE 0.0 mm")) << out;
  // GPU time / 1000 ms: a 160x120 frame takes well under a second, and more than nothing.
  const size_t at = out.find("vklabel / open3d, median ms per frame: GPU time ");
  ASSERT_NE(at, std::string::npos) << out;
  const double ratio = std::stod(out.substr(at + std::string("vklabel / open3d, median ms per frame: GPU time ").size()));
  EXPECT_GT(ratio, 0.0);
  EXPECT_LT(ratio, 1.0);
  // The frames' folder (named on the terminal; other runs may have their own) is gone afterwards.
  const std::string writing = "open3d peer: writing frames 10-13 to ";
  const size_t w = out.find(writing);
  ASSERT_NE(w, std::string::npos) << out;
  const fs::path folder = out.substr(w + writing.size(), out.find('\n', w) - w - writing.size());
  EXPECT_TRUE(contains(folder.filename().string(), "vklabel-bench-open3d-")) << folder;
  EXPECT_FALSE(fs::exists(folder)) << folder;

  // A failing peer fails the benchmark, naming it.
  ASSERT_NE(test::runCommand(bench + "'" + writeStubPeer(dir, "1.0", 3).string() + "'", &out), 0) << out;
  EXPECT_TRUE(contains(out, "open3d peer failed (exit status")) << out;
}

// --interleave: the peer waits before its first frame and after each turn of 2 frames for
// vklabel to fuse them; the ratio per turn is printed.
TEST(BenchFuseCli, InterleavedPeerTakesTurns) {
  VKLABEL_REQUIRE_DATA(log, "7scenes-redkitchen-seq01");
  const fs::path dir = test::freshOutputDir("bench_fuse_open3d_turns");
  const std::string bench = test::vklabelBinary() + " bench fuse '" + log.string() +
                            "' --start 10 --frames 5 --downsample 4 --no-loop-closure --open3d python3 "
                            "--open3d-voxel 0.02 --open3d-script ";
  std::string out;
  ASSERT_EQ(test::runCommand(bench + "'" + writeStubPeer(dir, "1000.0", 0).string() + "' --interleave 2", &out), 0)
      << out;
  EXPECT_TRUE(contains(out, "--step 2")) << out;
  // Turns [0, 2), [2, 4), [4, 5): three waits, three medians, in that order.
  size_t at = 0;
  for (const char* line : {"step: waiting before frame 0", "step: frames 0-1: median", "step: waiting before frame 2",
                           "step: frames 2-3: median", "step: waiting before frame 4", "step: frames 4-4: median",
                           "open3d slam.Model per frame"}) {
    const size_t next = out.find(line, at);
    ASSERT_NE(next, std::string::npos) << line << " after offset " << at << ":\n" << out;
    at = next;
  }
  const std::string per_turn = "vklabel / open3d per turn (each side's median ms over the same frames), 3 turns: "
                               "GPU time median ";
  const size_t r = out.find(per_turn);
  ASSERT_NE(r, std::string::npos) << out;
  const double ratio = std::stod(out.substr(r + per_turn.size()));
  EXPECT_GT(ratio, 0.0);
  EXPECT_LT(ratio, 1.0);
  EXPECT_TRUE(contains(out, "ATE (open3d slam.Model vs ground truth, 5 poses): RMSE 0.0 mm")) << out;
  // A peer that ends before its turns fails the benchmark, naming it.
  ASSERT_NE(test::runCommand(bench + "'" + writeStubPeer(dir, "1.0", 3).string() + "' --interleave 9", &out), 0);
  EXPECT_TRUE(contains(out, "open3d peer failed (exit status 3)")) << out;
}

// bench loop plays a real log as a loop (--sequence) with its frames decoded inline or on reader
// threads: the same loop either way, each pass judged against the log's ground truth.
TEST(BenchLoopCli, ASequenceReadInlineOrOnReaderThreadsIsTheSameLoop) {
  VKLABEL_REQUIRE_DATA(log, "7scenes-redkitchen-seq01");
  const std::string bench =
      test::vklabelBinary() + " bench loop '" + log.string() + "' --sequence 20-29,29-20 --downsample 4 --quiet";
  auto result = [](const std::string& out) {
    const size_t a = out.find("ATE RMSE (corrected trajectory)"), b = out.find("wall time per frame with");
    return a == std::string::npos || b == std::string::npos ? std::string() : out.substr(a, b - a);
  };
  std::string inline_out, threads_out, bad_out;
  ASSERT_EQ(test::runCommand(bench + " --frame-reader inline", &inline_out), 0) << inline_out;
  ASSERT_EQ(test::runCommand(bench + " --frame-reader thread --reader-threads 3", &threads_out), 0) << threads_out;
  ASSERT_FALSE(result(inline_out).empty()) << inline_out;
  EXPECT_EQ(result(inline_out), result(threads_out)) << "three readers deliver the sequence's frames in order";
  EXPECT_TRUE(contains(inline_out, "20 frames (stride 1; the way out: the first 10) at 160x120; frames decoded "
                                   "before each frame's timers")) << inline_out;
  EXPECT_TRUE(contains(threads_out, "frames decoded on 3 reader threads during fusion")) << threads_out;
  EXPECT_TRUE(contains(threads_out, "end to end (frames read and decoded included) with / without loop closure: "))
      << threads_out;
  EXPECT_TRUE(contains(threads_out, "acceptance (issue #25): loops closed ")) << threads_out;
  // A malformed frame list fails, naming the item.
  EXPECT_NE(test::runCommand(test::vklabelBinary() + " bench loop '" + log.string() + "' --sequence 0-9,x-3", &bad_out),
            0);
  EXPECT_TRUE(contains(bad_out, "x-3")) << bad_out;
}

// Frames decoded inline or on the reader thread (--frame-reader) are the same frames: the same
// trajectory and map.
TEST(BenchFuseCli, FrameReadersFuseTheSameFrames) {
  VKLABEL_REQUIRE_DATA(log, "7scenes-redkitchen-seq01");
  const std::string bench =
      test::vklabelBinary() + " bench fuse '" + log.string() + "' --start 20 --frames 8 --downsample 4 --no-loop-closure";
  auto result = [](const std::string& out) {
    const size_t a = out.find("ATE (corrected trajectory"), b = out.find(" bytes per surfel");
    return a == std::string::npos || b == std::string::npos ? std::string() : out.substr(a, b - a);
  };
  std::string inline_out, thread_out, threads_out, bad_out;
  ASSERT_EQ(test::runCommand(bench + " --frame-reader inline", &inline_out), 0) << inline_out;
  ASSERT_EQ(test::runCommand(bench + " --frame-reader thread --reader-threads 1", &thread_out), 0) << thread_out;
  ASSERT_EQ(test::runCommand(bench + " --frame-reader thread --reader-threads 3", &threads_out), 0) << threads_out;
  ASSERT_FALSE(result(inline_out).empty()) << inline_out;
  EXPECT_EQ(result(inline_out), result(thread_out));
  EXPECT_EQ(result(inline_out), result(threads_out)) << "three readers deliver the frames in order";
  EXPECT_TRUE(contains(inline_out, "8 frames at 160x120; frames decoded before each frame's timers")) << inline_out;
  // The device's speed over the run, from the same work every frame (the first and last 2 frames).
  EXPECT_TRUE(contains(inline_out, "device speed over the run: preprocessing (the same work every frame) took "))
      << inline_out;
  EXPECT_TRUE(contains(thread_out, "frames decoded on 1 reader thread during")) << thread_out;
  EXPECT_TRUE(contains(threads_out, "frames decoded on 3 reader threads")) << threads_out;
  EXPECT_TRUE(contains(inline_out, "end to end (frames read and decoded included): 8 frames in")) << inline_out;
  EXPECT_TRUE(contains(inline_out, "round trips per frame: queue submissions median 3")) << inline_out;
  EXPECT_NE(test::runCommand(bench + " --frame-reader sometimes", &bad_out), 0) << bad_out;
  EXPECT_TRUE(contains(bad_out, "--frame-reader")) << bad_out;
}
