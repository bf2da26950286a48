// Loop closure on real data: 7-Scenes RedKitchen seq-01 played there and back (io::sequenceView,
// frames 0 -> 499 -> 0, every 2nd frame at 160x120, the active window shortened alike). The way
// back revisits the way out; loops must close there, and every accepted event must move the pose
// onto the map the way out built, never away from the truth (a wrong loop would deform the map).
#include <gtest/gtest.h>

#include "core/eval/trajectory_metrics.h"
#include "core/fusion/fuse_job.h"
#include "core/fusion/fusion_engine.h"
#include "core/io/sequence_view.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"
#include "tools/vklabel/bench/loop_sequences.h"

namespace vklabel {
namespace {

using RealLoopTest = test::GpuTest;

TEST_F(RealLoopTest, ThereAndBackClosesLoopsThatAgreeWithTheTruth) {
  VKLABEL_REQUIRE_DATA(dir, "7scenes-redkitchen-seq01");
  constexpr int kStride = 2, kDownsample = 4;
  const std::vector<size_t> played = io::parseFrameList("0-499,499-0");
  std::vector<size_t> order;
  for (size_t k = 0; k < played.size(); k += kStride) order.push_back(played[k]);
  auto log = io::sequenceView(io::openLog(dir.string()), order);
  const Trajectory truth = *log->groundTruth();
  ASSERT_EQ(truth.size(), order.size());
  const Intrinsics K = fusion::fusedIntrinsics(*log, kDownsample);
  const auto downsample = fusion::downsampler(kDownsample);

  struct Run {
    std::vector<fusion::FrameResult> frames;
    double ate = 0;
  };
  auto run = [&](bool loop_closure) {
    fusion::FusionConfig c;
    c.loop_closure = loop_closure;
    c.active_window = 200 / kStride;  // as many seconds as at the full frame rate
    c.unstable_window = 20 / kStride;
    fusion::FusionEngine engine(ctx(), K, c);
    Run out;
    for (size_t k = 0; k < order.size(); ++k) out.frames.push_back(engine.processFrame(downsample(log->read(k))));
    Trajectory estimate;
    for (size_t k = 0; k < order.size(); ++k) estimate.poses.push_back({truth.poses[k].timestamp, engine.trajectory()[k]});
    out.ate = eval::computeAte(truth, estimate).translation.rmse;
    return out;
  };
  const Run on = run(true), off = run(false);
  // Every event against the pose before it and the first visit to the log frame nearest it, as
  // `bench loop` judges them (the stride plays the even frames out and the odd ones back).
  cli::BenchRun judged;
  judged.results = on.frames;
  int loops = 0;
  for (const cli::EventCheck& c : cli::checkLoopEvents(judged, order, truth, kStride)) {
    const fusion::FrameResult& r = on.frames[size_t(c.frame)];
    loops += r.loop.kind == fusion::LoopKind::Local || r.loop.kind == fusion::LoopKind::Global;
    std::printf("frame %d (log %zu): %s loop, correction %.1f mm, covariance %.3g, inliers %.2f; pose error %.1f "
                "mm / %.2f deg (reference %.1f mm / %.2f deg)\n", c.frame, order[size_t(c.frame)], c.kind.c_str(),
                1e3 * r.loop.correction_m, r.loop.covariance, r.loop.inlier_fraction, 1e3 * c.after.m, c.after.deg,
                1e3 * c.reference.m, c.reference.deg);
    EXPECT_FALSE(c.wrong) << "frame " << c.frame << ": a wrong " << c.kind << " loop moved the pose away from the truth";
  }
  std::printf("ATE with / without loop closure: %.1f / %.1f mm, %d loops\n", 1e3 * on.ate, 1e3 * off.ate, loops);
  EXPECT_GE(loops, 1) << "the revisit closes a loop";
  // Measured on lavapipe: 26.3 / 41.7 mm (63 %); 43.6 mm (104 %) when a loop moved the
  // re-observed old surfels too and a global loop relaxed the whole graph (docs/benchmarks.md).
  EXPECT_LE(on.ate, 0.75 * off.ate) << "closing the loop brings the trajectory nearer the truth";
}

}  // namespace
}  // namespace vklabel
