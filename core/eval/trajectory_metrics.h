#pragma once
// TUM RGB-D benchmark trajectory metrics (Sturm et al., IROS 2012): absolute trajectory error
// (ATE) after aligning the estimate to the ground truth, and relative pose error (RPE).
#include <cstddef>
#include <utility>
#include <vector>

#include "core/eval/association.h"
#include "core/eval/umeyama.h"
#include "core/types/trajectory.h"

namespace vklabel::eval {

// Summary of a list of errors, as numpy/evo compute it (std is the population std, ddof = 0;
// median averages the two middle values of an even count).
struct ErrorStats {
  size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
  double sse = 0;  // sum of squared errors
};
// Throws vklabel::Error for an empty list.
ErrorStats errorStats(const std::vector<double>& errors);

// Rotation angle of R in radians, in [0, pi]; accurate near 0 too (unlike acos of the trace).
double rotationAngle(const Eigen::Matrix3d& R);

struct AteOptions {
  double max_diff = 0.02;   // association window, seconds
  bool with_scale = false;  // Sim(3) alignment (monocular estimates); TUM's ATE is rigid
};

struct AteResult {
  std::vector<PosePair> pairs;  // sorted by time
  Similarity alignment;         // estimate frame -> ground-truth frame
  std::vector<double> errors;   // per pair |p_gt - alignment(p_est)|, metres
  ErrorStats translation;
};

// Associates, aligns the associated estimated positions onto the ground-truth ones and reports
// the remaining position errors. Throws vklabel::Error when fewer than 3 pairs associate.
AteResult computeAte(const Trajectory& gt, const Trajectory& est, const AteOptions& options = {});

enum class DeltaUnit { Frames, Seconds };

struct RpeOptions {
  double delta = 1.0;  // frames (a positive integer) or seconds (> 0)
  DeltaUnit unit = DeltaUnit::Frames;
  double max_diff = 0.02;  // association window, seconds
};

struct RpeResult {
  std::vector<PosePair> pairs;                      // associated poses, sorted by time
  std::vector<std::pair<size_t, size_t>> intervals;  // (i, j), indices into `pairs`
  std::vector<double> translation_errors;           // metres, one per interval
  std::vector<double> rotation_errors_deg;          // degrees, one per interval
  ErrorStats translation, rotation_deg;
};

// Over the associated poses, for each interval (i, j):
//   E = (G_i^-1 G_j)^-1 (P_i^-1 P_j)   (G ground truth, P estimate)
// translation error |t(E)|, rotation error angle(R(E)). Intervals:
//  - Frames: every (i, i + delta) with i + delta < pairs.size() (evo: --delta_unit f, and
//    --all_pairs when delta > 1);
//  - Seconds: for every i, j = the pair whose est stamp is closest to t_i + delta; the interval
//    is dropped when j is the last pair or j == i (TUM evaluate_rpe.py --fixed_delta).
// Throws vklabel::Error when no interval remains.
RpeResult computeRpe(const Trajectory& gt, const Trajectory& est, const RpeOptions& options = {});

}  // namespace vklabel::eval
