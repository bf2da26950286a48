// io::sequenceView and io::parseFrameList: a real log played in another order, with its truth.
#include <gtest/gtest.h>

#include "core/io/frame_source.h"
#include "core/io/sequence_view.h"
#include "tests/io/io_test_util.h"

namespace vklabel::io {
namespace {

using test::dataPath;

TEST(FrameList, RangesRunBothWaysAndSingleFramesJoin) {
  EXPECT_EQ(parseFrameList("0-3,3-1"), (std::vector<size_t>{0, 1, 2, 3, 3, 2, 1}));
  EXPECT_EQ(parseFrameList("5,2-2,7"), (std::vector<size_t>{5, 2, 7}));
}

TEST(FrameList, MalformedItemsAreNamed) {
  for (const char* bad : {"", "0-", "a-3", "1,,2", "-4", "3-x", "1.5"}) {
    try {
      parseFrameList(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("frame list"), std::string::npos) << e.what();
    }
  }
}

TEST(SequenceView, PlaysFramesInOrderWithMonotonicTimeAndTheirTruth) {
  VKLABEL_REQUIRE_DATA(dir, "7scenes-redkitchen-seq01");
  auto base = openLog(dir.string());
  const Trajectory base_truth = *base->groundTruth();
  const Frame f7 = base->read(7);
  auto view = sequenceView(std::move(base), {3, 7, 7, 1}, 30.0);
  ASSERT_EQ(view->size(), 4u);
  EXPECT_EQ(view->format(), LogFormat::SevenScenes);
  const Frame f = view->read(1);
  EXPECT_EQ(f.index, 1);
  EXPECT_DOUBLE_EQ(f.timestamp, 1.0 / 30.0);
  EXPECT_EQ(f.depth.data, f7.depth.data);
  for (size_t k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(view->timestamp(k), double(k) / 30.0);
  const auto truth = view->groundTruth();
  ASSERT_TRUE(truth);
  ASSERT_EQ(truth->size(), 4u);
  const size_t order[] = {3, 7, 7, 1};
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_DOUBLE_EQ(truth->poses[k].timestamp, double(k) / 30.0);
    EXPECT_TRUE(truth->poses[k].T_world_camera.isApprox(base_truth.poses[order[k]].T_world_camera)) << k;
  }
}

TEST(SequenceView, FramesOutsideTheLogAreRefused) {
  VKLABEL_REQUIRE_DATA(dir, "7scenes-redkitchen-seq01");
  auto base = openLog(dir.string());
  const size_t n = base->size();
  try {
    sequenceView(std::move(base), {0, n});
    ADD_FAILURE() << "accepted frame " << n;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("names frame " + std::to_string(n)), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vklabel::io
