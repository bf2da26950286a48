// TUM associate.py rule on hand-made stamps (binary fractions, so differences are exact).
#include <gtest/gtest.h>

#include "core/eval/association.h"
#include "core/io/trajectory_io.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

using namespace vklabel;
using eval::PosePair;

TEST(Association, NearestWithinWindowEachStampOnce) {
  // 0.5 and 1.5 tie for gt 1.0 (diff 0.5): the smaller est stamp wins, 1.5 stays unmatched;
  // gt 3.0 has nothing within 0.5; est 9 neither.
  const std::vector<double> gt{0.0, 1.0, 2.0, 3.0};
  const std::vector<double> est{0.125, 0.5, 1.5, 2.25, 9.0};
  const auto pairs = eval::associate(gt, est, 0.5);
  EXPECT_EQ(pairs, (std::vector<PosePair>{{0, 0}, {1, 1}, {2, 3}}));
}

TEST(Association, GreedyBySmallestDifference) {
  // gt 0.375 is closest to both estimates (0.125 each); it takes 0.25 (smaller stamp) first, and
  // gt 0 may not reuse 0.25: greedy, not a maximum matching -- as TUM's associate.py.
  EXPECT_EQ(eval::associate({0.0, 0.375}, {0.25, 0.5}, 0.25), (std::vector<PosePair>{{1, 0}}));
  // A closer later pair steals the estimate from an earlier gt stamp.
  EXPECT_EQ(eval::associate({0.0, 0.125}, {0.1}, 0.25), (std::vector<PosePair>{{1, 0}}));
}

TEST(Association, WindowIsInclusive) {
  EXPECT_EQ(eval::associate({1.0}, {1.25}, 0.25).size(), 1u);
  EXPECT_EQ(eval::associate({1.0}, {1.2500001}, 0.25).size(), 0u);
  EXPECT_EQ(eval::associate({1.0}, {1.0}, 0.0).size(), 1u);
}

TEST(Association, UnsortedInputSortedOutput) {
  const auto pairs = eval::associate({2.0, 0.0, 1.0}, {1.0, 2.0, 0.0}, 0.01);
  EXPECT_EQ(pairs, (std::vector<PosePair>{{1, 2}, {2, 0}, {0, 1}}));
}

TEST(Association, RejectsNegativeWindow) {
  EXPECT_THROW(eval::associate({0.0}, {0.0}, -0.1), Error);
}

TEST(Association, RealTrajectories) {
  VKLABEL_REQUIRE_DATA(gt1, "tum-trajectories/freiburg1_xyz-groundtruth.txt");
  VKLABEL_REQUIRE_DATA(est1, "tum-trajectories/freiburg1_xyz-rgbdslam.txt");
  VKLABEL_REQUIRE_DATA(gt2, "tum-trajectories/fr2_desk_groundtruth.txt");
  VKLABEL_REQUIRE_DATA(est2, "tum-trajectories/fr2_desk_ORB.txt");
  // evo finds 786 too. For fr2/desk it finds 2225: across two gaps in the ground truth it pairs
  // one gt pose with two estimates, which the one-use rule does not.
  EXPECT_EQ(eval::associate(io::readTrajectory(gt1.string()), io::readTrajectory(est1.string())).size(), 786u);
  EXPECT_EQ(eval::associate(io::readTrajectory(gt2.string()), io::readTrajectory(est2.string())).size(), 2223u);
}
