// The batch scheduler alone: slots per device, scenes in order, the least busy device first.
#include <gtest/gtest.h>

#include "core/batch/scheduler.h"
#include "core/types/error.h"

namespace vklabel::batch {
namespace {

TEST(Scheduler, OneSharedDeviceRunsJobsScenesAtOnce) {
  Scheduler s({""}, 2, {0, 1, 2});
  const auto a = s.next(), b = s.next();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->scene, 0);
  EXPECT_EQ(b->scene, 1);
  EXPECT_NE(a->slot, b->slot);
  EXPECT_EQ(a->device, "");
  EXPECT_FALSE(s.next()) << "both slots are busy";
  s.finished(b->slot);
  const auto c = s.next();
  ASSERT_TRUE(c);
  EXPECT_EQ(c->scene, 2);
  EXPECT_EQ(c->slot, b->slot);
  EXPECT_FALSE(s.next()) << "no scene waits";
  EXPECT_FALSE(s.done());
  s.finished(a->slot);
  s.finished(c->slot);
  EXPECT_TRUE(s.done());
  EXPECT_THROW(s.finished(a->slot), Error);
}

TEST(Scheduler, SpreadsScenesOverDevices) {
  Scheduler s({"0", "1"}, 2, {5, 6, 7, 8, 9});
  std::vector<Assignment> got;
  while (auto a = s.next()) got.push_back(*a);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].device, "0");
  EXPECT_EQ(got[1].device, "1");
  EXPECT_EQ(got[2].device, "0");
  EXPECT_EQ(got[3].device, "1");
  for (size_t k = 0; k < got.size(); ++k) EXPECT_EQ(got[k].scene, int(5 + k));
  s.finished(got[1].slot);  // device 1 has a free slot now
  const auto next = s.next();
  ASSERT_TRUE(next);
  EXPECT_EQ(next->scene, 9);
  EXPECT_EQ(next->device, "1");
  EXPECT_EQ(s.busy(), 4);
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
