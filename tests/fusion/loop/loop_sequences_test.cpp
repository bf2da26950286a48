// How `vklabel bench loop --sequence` judges a run against the log's ground truth
// (tools/vklabel/bench/loop_sequences.h), on hand-made runs: a camera moving 1 cm along x per log
// frame, tracked exactly on the way out and 5 cm off in y on the way back.
#include <gtest/gtest.h>

#include "tools/vklabel/bench/loop_sequences.h"

namespace vklabel::cli {
namespace {

Eigen::Isometry3d at(double x, double y = 0, double z = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

// Log frame f's true pose; position k of the sequence plays frames[k], stamped k / 30 s.
struct HandMadeRun {
  std::vector<size_t> frames;
  Trajectory truth;
  BenchRun run;
  size_t way_out = 0;

  HandMadeRun(std::vector<size_t> played, size_t stride) : frames(std::move(played)) {
    way_out = wayOutLength(frames, stride);
    for (size_t k = 0; k < frames.size(); ++k) {
      const double t = double(k) / 30.0, x = 0.01 * double(frames[k]);
      truth.poses.push_back({t, at(x)});
      fusion::FrameResult r;
      r.index = int(k);
      r.status = fusion::TrackingStatus::Tracked;
      r.T_world_camera = at(x, k < way_out ? 0.0 : 0.05);  // the way back drifted 5 cm
      run.results.push_back(r);
      run.trajectory.poses.push_back({t, r.T_world_camera});
    }
  }
  // An event at position k that left the pose `error_m` off the truth along z.
  void event(size_t k, fusion::LoopKind kind, double error_m) {
    fusion::FrameResult& r = run.results[k];
    const Eigen::Isometry3d before = r.T_world_camera;
    r.T_world_camera = at(0.01 * double(frames[k]), 0.0, error_m);
    r.loop.kind = kind;
    r.loop.deformed = kind != fusion::LoopKind::Relocalisation;
    r.loop.correction = r.T_world_camera * before.inverse();
    run.trajectory.poses[k].T_world_camera = r.T_world_camera;
  }
};

std::vector<size_t> everyOther(const std::vector<size_t>& v) {
  std::vector<size_t> out;
  for (size_t k = 0; k < v.size(); k += 2) out.push_back(v[k]);
  return out;
}

TEST(LoopSequences, PresetsAndFrameLists) {
  EXPECT_EQ(loopSequenceFrames("there-and-back").size(), 1000u);
  EXPECT_EQ(loopSequenceFrames("3-1,7"), (std::vector<size_t>{3, 2, 1, 7}));
  EXPECT_THROW(loopSequenceFrames("back-and-forth"), Error);
  // Every 2nd frame of 0-9,9-0 plays the even frames out and the odd ones back.
  const std::vector<size_t> strided = everyOther(loopSequenceFrames("0-9,9-0"));
  EXPECT_EQ(strided, (std::vector<size_t>{0, 2, 4, 6, 8, 9, 7, 5, 3, 1}));
  EXPECT_EQ(wayOutLength(strided, 2), 5u);
  EXPECT_EQ(wayOutLength(strided, 1), 1u);
}

// An event's pose is judged against the first visit of the nearest way-out frame, at most the
// stride away: under a stride no log frame is played twice.
TEST(LoopSequences, EventsAreJudgedAgainstTheNearestFirstVisitUnderAStride) {
  HandMadeRun h(everyOther(loopSequenceFrames("0-9,9-0")), 2);
  h.event(6, fusion::LoopKind::Local, 0.0);             // log frame 7: onto the truth (it was 5 cm off)
  h.event(7, fusion::LoopKind::Local, 0.10);            // log frame 5: 10 cm off, worse than before (5 cm)
  h.event(8, fusion::LoopKind::Relocalisation, 0.05);   // log frame 3: 5 cm off; first visit (frame 2) exact
  const std::vector<EventCheck> checks = checkLoopEvents(h.run, h.frames, h.truth, 2);
  ASSERT_EQ(checks.size(), 3u);
  EXPECT_EQ(checks[0].frame, 6);
  EXPECT_FALSE(checks[0].wrong);
  EXPECT_NEAR(checks[0].after.m, 0.0, 1e-9);
  EXPECT_TRUE(checks[1].wrong) << "moved 10 cm from the truth, from 5 cm before it";
  EXPECT_NEAR(checks[1].reference.m, 0.05, 1e-9);
  EXPECT_TRUE(checks[2].wrong) << "a relocalisation 5 cm from where the way out was, exactly, at frame 2";
  EXPECT_NEAR(checks[2].reference.m, 0.0, 1e-9);
}

TEST(LoopSequences, TheWayBackIsMeasuredAgainstItsFirstVisits) {
  HandMadeRun h(everyOther(loopSequenceFrames("0-9,9-0")), 2);
  const TrajectorySplit split = splitTrajectoryError(h.run, h.frames, h.truth, h.way_out, 2);
  EXPECT_EQ(split.revisits, 5u) << "log frames 9, 7, 5, 3, 1 against 8, 6, 4, 2, 0";
  EXPECT_NEAR(split.revisit_m, 0.05, 1e-9);
  EXPECT_GT(split.way_back_m, split.way_out_m);
}

TEST(LoopSequences, AJumpIsRecoveredAtTheFirstEventAfterIt) {
  HandMadeRun h(loopSequenceFrames("0-5,2-0"), 1);  // 0..5 then a jump back to 2 at position 6
  h.run.results[6].T_world_camera = at(0.3);         // fused 28 cm off before relocalising
  h.event(7, fusion::LoopKind::Relocalisation, 0.0);
  const std::vector<JumpRecovery> jumps = jumpRecoveries(h.run, h.frames, h.truth, 1);
  ASSERT_EQ(jumps.size(), 1u);
  EXPECT_EQ(jumps[0].at, 6);
  EXPECT_EQ(jumps[0].frames, 1);
  EXPECT_EQ(jumps[0].fused_wrong, 1);
}

}  // namespace
}  // namespace vklabel::cli
