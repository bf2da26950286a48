// The batch scheduler alone, with injected device lists: slots per device, scenes in manifest
// order to whichever device frees up first, a failing device's scenes run elsewhere, and a
// re-run after a kill that finishes every scene exactly once.
#include <gtest/gtest.h>

#include <functional>
#include <map>

#include "core/batch/scheduler.h"
#include "core/types/error.h"

namespace vklabel::batch {
namespace {

struct Ran {
  int scene, device;
  bool ok;
  SceneOutcome outcome = SceneOutcome::Done;  // what finished() said; not compared
  bool operator==(const Ran& o) const { return scene == o.scene && device == o.device && ok == o.ok; }
};

// Runs the scheduler to the end in simulated time: each worker takes seconds(scene, device) and
// succeeds when ok(scene, device); the earliest to end finishes first (the lower slot on ties).
std::vector<Ran> simulate(Scheduler& s, const std::function<double(int, int)>& seconds,
                          const std::function<bool(int, int)>& ok) {
  std::vector<Ran> ran;
  std::multimap<std::pair<double, int>, Assignment> ends;  // (end time, slot)
  double now = 0;
  while (!s.done()) {
    while (auto a = s.next()) ends.emplace(std::pair(now + seconds(a->scene, a->device), a->slot), *a);
    if (ends.empty()) {
      ADD_FAILURE() << "the scheduler waits for nothing";
      break;
    }
    const auto first = ends.begin();
    const Assignment a = first->second;
    now = first->first.first;
    ends.erase(first);
    const bool good = ok(a.scene, a.device);
    const SceneOutcome outcome = s.finished(a.slot, good, seconds(a.scene, a.device));
    ran.push_back({a.scene, a.device, good, outcome});
  }
  return ran;
}

TEST(Scheduler, OneSharedDeviceRunsJobsScenesAtOnce) {
  Scheduler s({""}, 2, {0, 1, 2});
  const auto a = s.next(), b = s.next();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->scene, 0);
  EXPECT_EQ(b->scene, 1);
  EXPECT_NE(a->slot, b->slot);
  EXPECT_EQ(a->device_arg, "");
  EXPECT_FALSE(s.next()) << "both slots are busy";
  s.finished(b->slot, true, 1);
  const auto c = s.next();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->scene, 2);
  EXPECT_EQ(c->slot, b->slot);
  EXPECT_FALSE(s.next()) << "no scene waits";
  EXPECT_FALSE(s.done());
  s.finished(a->slot, true, 1);
  s.finished(c->slot, true, 1);
  EXPECT_TRUE(s.done());
  EXPECT_EQ(s.tallies()[0].done, 3);
  EXPECT_THROW(s.finished(a->slot, true, 1), Error);
}

TEST(Scheduler, SpreadsScenesOverDevices) {
  Scheduler s({"0", "1"}, 2, {5, 6, 7, 8, 9});
  std::vector<Assignment> got;
  while (auto a = s.next()) got.push_back(*a);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].device_arg, "0");
  EXPECT_EQ(got[1].device_arg, "1");
  EXPECT_EQ(got[2].device_arg, "0");
  EXPECT_EQ(got[3].device_arg, "1");
  for (size_t k = 0; k < got.size(); ++k) EXPECT_EQ(got[k].scene, int(5 + k));
  s.finished(got[1].slot, true, 1);  // device 1 has a free slot now
  const auto next = s.next();
  ASSERT_TRUE(next);
  EXPECT_EQ(next->scene, 9);
  EXPECT_EQ(next->device, 1);
  EXPECT_EQ(s.busy(), 4);
  EXPECT_EQ(s.tallies()[0].running, 2);
  EXPECT_EQ(s.tallies()[1].running, 2);
}

TEST(Scheduler, TheDeviceThatFreesUpFirstTakesTheNextScene) {
  // Device 0 is three times as fast: it takes every scene it frees up for, in manifest order.
  Scheduler s({"0", "1"}, 1, {0, 1, 2, 3, 4, 5});
  const auto ran = simulate(
      s, [](int, int device) { return device == 0 ? 1.0 : 3.0; }, [](int, int) { return true; });
  // In the order they finish: s0 at 1, s2 at 2, at 3 s3 (slot 0 first, so s4 goes to device 0)
  // and s1 (then s5 to device 1), s4 at 4, s5 at 6.
  const std::vector<Ran> want = {{0, 0, true}, {2, 0, true}, {3, 0, true}, {1, 1, true}, {4, 0, true}, {5, 1, true}};
  EXPECT_EQ(ran, want);
  EXPECT_EQ(s.tallies()[0].done, 4);
  EXPECT_EQ(s.tallies()[1].done, 2);
  EXPECT_DOUBLE_EQ(s.tallies()[0].busy_seconds, 4.0);
  EXPECT_DOUBLE_EQ(s.tallies()[1].busy_seconds, 6.0);
}

TEST(Scheduler, AFailingDevicesScenesRunOnTheOthers) {
  // Device 1 fails everything it runs, fast: it is retired after kFailuresToRetire scenes, and
  // each scene it failed runs again on another device. Every scene ends done exactly once.
  Scheduler s({"0", "1", "2"}, 1, {0, 1, 2, 3, 4, 5, 6, 7});
  const auto ran = simulate(
      s, [](int, int device) { return device == 1 ? 0.1 : 1.0; }, [](int, int device) { return device != 1; });
  std::map<int, int> done_count, runs;
  for (const Ran& r : ran) {
    ++runs[r.scene];
    if (r.ok) {
      ++done_count[r.scene];
    } else {
      EXPECT_EQ(r.device, 1);
    }
  }
  for (int scene = 0; scene < 8; ++scene) {
    EXPECT_EQ(done_count[scene], 1) << "scene " << scene;
    EXPECT_LE(runs[scene], Scheduler::kMaxAttempts) << "scene " << scene;
  }
  EXPECT_TRUE(s.tallies()[1].retired);
  EXPECT_EQ(s.tallies()[1].failed, Scheduler::kFailuresToRetire);
  EXPECT_EQ(s.tallies()[1].done, 0);
  EXPECT_EQ(s.tallies()[0].done + s.tallies()[2].done, 8);
  EXPECT_TRUE(s.failedScenes().empty());
}

TEST(Scheduler, ASceneThatFailsEverywhereFailsAfterTwoDevices) {
  Scheduler s({"0", "1"}, 1, {0, 1, 2, 3});
  const auto ran = simulate(
      s, [](int, int) { return 1.0; }, [](int scene, int) { return scene != 1; });
  std::vector<int> devices_of_1;
  std::vector<SceneOutcome> outcomes_of_1;
  for (const Ran& r : ran) {
    if (r.scene != 1) {
      EXPECT_EQ(r.outcome, SceneOutcome::Done);
      continue;
    }
    devices_of_1.push_back(r.device);
    outcomes_of_1.push_back(r.outcome);
  }
  EXPECT_EQ(outcomes_of_1, (std::vector<SceneOutcome>{SceneOutcome::Retry, SceneOutcome::Failed}));
  ASSERT_EQ(devices_of_1.size(), 2u);
  EXPECT_NE(devices_of_1[0], devices_of_1[1]) << "the second try is on the other device";
  EXPECT_EQ(s.failedScenes(), std::vector<int>{1});
  EXPECT_FALSE(s.tallies()[0].retired || s.tallies()[1].retired) << "one bad scene retires no device";
  EXPECT_EQ(ran.size(), 5u);
}

TEST(Scheduler, TheLastDeviceIsNeverRetired) {
  // One device (or all but one retired): failures are the scenes', each is tried once.
  Scheduler s({"0"}, 2, {0, 1, 2, 3});
  const auto ran = simulate(
      s, [](int, int) { return 1.0; }, [](int, int) { return false; });
  EXPECT_EQ(ran.size(), 4u);
  for (const Ran& r : ran) EXPECT_EQ(r.outcome, SceneOutcome::Failed) << "scene " << r.scene;
  EXPECT_FALSE(s.tallies()[0].retired);
  EXPECT_EQ(s.failedScenes(), (std::vector<int>{0, 1, 2, 3}));
}

TEST(Scheduler, ResumeAfterAKillRunsEveryUnfinishedSceneOnce) {
  // First run: killed after three scenes finished, with two still running (their markers say
  // not done). The re-run gets what is not done, as scenesToRun gives it.
  std::map<int, int> done_count;
  {
    Scheduler s({"0", "1"}, 1, {0, 1, 2, 3, 4, 5});
    std::vector<Assignment> running;
    for (int finished = 0; finished < 3;) {
      while (auto a = s.next()) running.push_back(*a);
      const Assignment a = running.front();
      running.erase(running.begin());
      s.finished(a.slot, true, 1);
      ++done_count[a.scene];
      ++finished;
    }
    while (auto a = s.next()) running.push_back(*a);
    EXPECT_EQ(s.busy(), 2) << "two workers run when the batch is killed";
  }
  std::vector<int> todo;
  for (int scene = 0; scene < 6; ++scene)
    if (!done_count.count(scene)) todo.push_back(scene);
  EXPECT_EQ(todo.size(), 3u);
  Scheduler again({"0", "1"}, 1, todo);
  for (const Ran& r : simulate(
           again, [](int, int) { return 1.0; }, [](int, int) { return true; }))
    ++done_count[r.scene];
  for (int scene = 0; scene < 6; ++scene) EXPECT_EQ(done_count[scene], 1) << "scene " << scene;
}

TEST(Scheduler, RefusesNoDevicesAndNoSlots) {
  EXPECT_THROW(Scheduler({}, 1, {0}), Error);
  EXPECT_THROW(Scheduler({""}, 0, {0}), Error);
  Scheduler empty({""}, 1, {});
  EXPECT_FALSE(empty.next());
  EXPECT_TRUE(empty.done());
}

}  // namespace
}  // namespace vklabel::batch
