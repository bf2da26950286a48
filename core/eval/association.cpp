#include "core/eval/association.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/types/error.h"

namespace vklabel::eval {

namespace {

std::vector<double> stampsOf(const Trajectory& traj) {
  std::vector<double> s;
  s.reserve(traj.size());
  for (const auto& p : traj.poses) s.push_back(p.timestamp);
  return s;
}

std::vector<size_t> sortedOrder(const std::vector<double>& stamps) {
  std::vector<size_t> order(stamps.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return stamps[a] < stamps[b]; });
  return order;
}

}  // namespace

std::vector<PosePair> associate(const std::vector<double>& gt_stamps,
                                const std::vector<double>& est_stamps, double max_diff) {
  VKL_CHECK(std::isfinite(max_diff) && max_diff >= 0.0)
      << "association: max time difference must be >= 0 s, got " << max_diff;

  // Candidates within the window. TUM builds all n*m pairs; a sliding window over the sorted
  // estimate stamps finds the same set in O(n * k).
  struct Candidate {
    double diff;
    size_t gt, est;
  };
  std::vector<Candidate> candidates;
  const std::vector<size_t> est_order = sortedOrder(est_stamps);
  size_t lo = 0;
  for (size_t g : sortedOrder(gt_stamps)) {
    const double t = gt_stamps[g];
    while (lo < est_order.size() && est_stamps[est_order[lo]] < t - max_diff) ++lo;
    for (size_t k = lo; k < est_order.size(); ++k) {
      const size_t e = est_order[k];
      const double diff = std::abs(t - est_stamps[e]);
      if (est_stamps[e] > t + max_diff) break;
      if (diff <= max_diff) candidates.push_back({diff, g, e});
    }
  }

  // TUM sorts (diff, t_gt, t_est) tuples; indices make duplicate stamps deterministic.
  std::sort(candidates.begin(), candidates.end(), [&](const Candidate& a, const Candidate& b) {
    if (a.diff != b.diff) return a.diff < b.diff;
    if (gt_stamps[a.gt] != gt_stamps[b.gt]) return gt_stamps[a.gt] < gt_stamps[b.gt];
    if (est_stamps[a.est] != est_stamps[b.est]) return est_stamps[a.est] < est_stamps[b.est];
    return a.gt != b.gt ? a.gt < b.gt : a.est < b.est;
  });
  std::vector<bool> gt_used(gt_stamps.size(), false), est_used(est_stamps.size(), false);
  std::vector<PosePair> pairs;
  for (const Candidate& c : candidates) {
    if (gt_used[c.gt] || est_used[c.est]) continue;
    gt_used[c.gt] = est_used[c.est] = true;
    pairs.push_back({c.gt, c.est});
  }
  std::sort(pairs.begin(), pairs.end(), [&](const PosePair& a, const PosePair& b) {
    if (gt_stamps[a.gt] != gt_stamps[b.gt]) return gt_stamps[a.gt] < gt_stamps[b.gt];
    return a.gt < b.gt;
  });
  return pairs;
}

std::vector<PosePair> associate(const Trajectory& gt, const Trajectory& est, double max_diff) {
  return associate(stampsOf(gt), stampsOf(est), max_diff);
}

}  // namespace vklabel::eval
