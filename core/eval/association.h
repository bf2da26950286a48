#pragma once
// Time association of two trajectories, as the TUM RGB-D benchmark's associate.py does it.
#include <cstddef>
#include <vector>

#include "core/types/trajectory.h"

namespace vklabel::eval {

// One associated pose pair: indices into the ground-truth and the estimated trajectory.
struct PosePair {
  size_t gt = 0;
  size_t est = 0;
  bool operator==(const PosePair&) const = default;
};

// Greedy unique association (TUM associate.py): every (gt, est) stamp pair with
// |t_gt - t_est| <= max_diff is a candidate; candidates are taken in order of increasing |diff|
// (ties by gt stamp, then est stamp, then index), skipping any whose gt or est pose is already
// used. So each pose is used at most once. The result is sorted by gt stamp.
// max_diff is in seconds and must be >= 0. The stamps need not be sorted.
std::vector<PosePair> associate(const std::vector<double>& gt_stamps,
                                const std::vector<double>& est_stamps, double max_diff = 0.02);
std::vector<PosePair> associate(const Trajectory& gt, const Trajectory& est, double max_diff = 0.02);

}  // namespace vklabel::eval
