#include "core/eval/trajectory_metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/types/error.h"

namespace vklabel::eval {

ErrorStats errorStats(const std::vector<double>& errors) {
  VKL_CHECK(!errors.empty()) << "error statistics of an empty list";
  ErrorStats s;
  s.count = errors.size();
  const double n = double(errors.size());
  double sum = 0.0;
  for (double e : errors) {
    sum += e;
    s.sse += e * e;
  }
  s.mean = sum / n;
  s.rmse = std::sqrt(s.sse / n);
  double var = 0.0;
  for (double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  s.min = sorted.front();
  s.max = sorted.back();
  const size_t mid = sorted.size() / 2;
  s.median = sorted.size() % 2 ? sorted[mid] : 0.5 * (sorted[mid - 1] + sorted[mid]);
  return s;
}

double rotationAngle(const Eigen::Matrix3d& R) {
  // sin from the skew part and cos from the trace: atan2 stays accurate at 0 and pi.
  const Eigen::Vector3d axis(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * axis.norm(), 0.5 * (R.trace() - 1.0));
}

AteResult computeAte(const Trajectory& gt, const Trajectory& est, const AteOptions& options) {
  AteResult r;
  r.pairs = associate(gt, est, options.max_diff);
  VKL_CHECK(r.pairs.size() >= 3) << "ATE: only " << r.pairs.size()
                                 << " poses associate within " << options.max_diff
                                 << " s (need 3): do the two trajectories share a time base?";
  std::vector<Eigen::Vector3d> x, y;
  x.reserve(r.pairs.size());
  y.reserve(r.pairs.size());
  for (const PosePair& p : r.pairs) {
    x.push_back(est.poses[p.est].T_world_camera.translation());
    y.push_back(gt.poses[p.gt].T_world_camera.translation());
  }
  r.alignment = alignUmeyama(x, y, options.with_scale);
  r.errors.reserve(x.size());
  for (size_t i = 0; i < x.size(); ++i) r.errors.push_back((y[i] - r.alignment.apply(x[i])).norm());
  r.translation = errorStats(r.errors);
  return r;
}

RpeResult computeRpe(const Trajectory& gt, const Trajectory& est, const RpeOptions& options) {
  VKL_CHECK(std::isfinite(options.delta) && options.delta > 0.0)
      << "RPE: delta must be > 0, got " << options.delta;
  const bool frames = options.unit == DeltaUnit::Frames;
  VKL_CHECK(!frames || options.delta == std::floor(options.delta))
      << "RPE: a delta in frames must be a whole number, got " << options.delta;

  RpeResult r;
  r.pairs = associate(gt, est, options.max_diff);
  // Intervals run along the estimate, in its time order (as both TUM and evo do).
  std::stable_sort(r.pairs.begin(), r.pairs.end(), [&](const PosePair& a, const PosePair& b) {
    return est.poses[a.est].timestamp < est.poses[b.est].timestamp;
  });
  const size_t n = r.pairs.size();
  auto stamp = [&](size_t k) { return est.poses[r.pairs[k].est].timestamp; };

  if (frames) {
    const size_t d = size_t(options.delta);
    for (size_t i = 0; i + d < n; ++i) r.intervals.emplace_back(i, i + d);
  } else {
    for (size_t i = 0; i < n; ++i) {
      // Closest stamp to t_i + delta (TUM find_closest_index), by binary search.
      const double target = stamp(i) + options.delta;
      size_t lo = i, hi = n;
      while (lo < hi) {
        const size_t mid = (lo + hi) / 2;
        if (stamp(mid) < target) lo = mid + 1; else hi = mid;
      }
      size_t j = std::min(lo, n - 1);
      if (j > i && std::abs(stamp(j - 1) - target) <= std::abs(stamp(j) - target)) --j;
      // TUM drops j == last: there the interval would be clamped at the trajectory's end.
      if (j != i && j != n - 1) r.intervals.emplace_back(i, j);
    }
  }
  VKL_CHECK(!r.intervals.empty()) << "RPE: no pose pair is " << options.delta
                                  << (frames ? " frames" : " s") << " apart among the " << n
                                  << " associated poses";

  for (const auto& [i, j] : r.intervals) {
    const Eigen::Isometry3d& Gi = gt.poses[r.pairs[i].gt].T_world_camera;
    const Eigen::Isometry3d& Gj = gt.poses[r.pairs[j].gt].T_world_camera;
    const Eigen::Isometry3d& Pi = est.poses[r.pairs[i].est].T_world_camera;
    const Eigen::Isometry3d& Pj = est.poses[r.pairs[j].est].T_world_camera;
    const Eigen::Isometry3d E = (Gi.inverse() * Gj).inverse() * (Pi.inverse() * Pj);
    r.translation_errors.push_back(E.translation().norm());
    r.rotation_errors_deg.push_back(rotationAngle(E.linear()) * 180.0 / std::numbers::pi);
  }
  r.translation = errorStats(r.translation_errors);
  r.rotation_deg = errorStats(r.rotation_errors_deg);
  return r;
}

}  // namespace vklabel::eval
