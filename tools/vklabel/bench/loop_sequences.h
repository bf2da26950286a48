#pragma once
// Real loops with ground truth for `vklabel bench loop --sequence`: a straight log played there
// and back, with a jump back or a kidnap (io::sequenceView), and what the loop closure did on
// them, judged against the log's ground truth.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/types/surfel_map.h"
#include "core/types/trajectory.h"
#include "tools/vklabel/bench/bench_fuse.h"

namespace vklabel::cli {

// A preset name (there-and-back, jump-back, kidnap) or a frame list ("0-300,120-0") -> the base
// log's frames in play order. Throws naming the presets when neither.
std::vector<size_t> loopSequenceFrames(const std::string& name_or_list);
const char* loopSequencePresets();  // "there-and-back (0-499,499-0), ..." for --help

// The first frames that run straight (each the previous + stride): "the way out"; the rest
// revisits.
size_t wayOutLength(const std::vector<size_t>& frames, size_t stride = 1);

// Pose error of T (fusion world = the first camera) against the truth G (G0: the first frame's).
struct PoseError {
  double m = 0, deg = 0;
};
PoseError poseError(const Eigen::Isometry3d& G0, const Eigen::Isometry3d& G, const Eigen::Isometry3d& T);

// Every accepted loop event (local, global, relocalised) checked against the truth: wrong when the
// pose it gave is farther from the truth than both the pose before it (local and global loops)
// and the pose of the first visit to the same frame, by more than tolerance_m or tolerance_deg.
// "The same frame" is the earlier played frame nearest it, at most `stride` log frames away (a
// stride over 0-499,499-0 plays the even frames out and the odd ones back).
struct EventCheck {
  int frame = 0;
  std::string kind;
  bool deformed = false;
  PoseError after, reference;
  bool wrong = false;
};
std::vector<EventCheck> checkLoopEvents(const BenchRun& run, const std::vector<size_t>& frames,
                                        const Trajectory& truth, size_t stride = 1, double tolerance_m = 0.03,
                                        double tolerance_deg = 3.0);

// Frames after each jump (frames[k] and frames[k-1] more than stride apart) until the engine
// relocalised or closed a loop there; -1: never.
struct JumpRecovery {
  int at = 0;         // sequence position of the jump
  int frames = -1;    // until relocalised / loop closed
  int fused_wrong = 0;  // frames fused before that with a pose > 10 cm from the truth
};
std::vector<JumpRecovery> jumpRecoveries(const BenchRun& run, const std::vector<size_t>& frames,
                                         const Trajectory& truth, size_t stride = 1);

// Where a loop's ATE comes from. way_out_m / way_back_m: the RMSE of the ATE's position errors
// (one alignment for the whole run) over the frames before / from `way_out`; loop closure can
// only fix what the way back adds. revisit_m: each frame of the way back against the first visit
// of the same log frame (as checkLoopEvents finds it), the RMSE of the error of the relative pose
// (T_first^-1 T_back against the truth's): 0 when the way back tracks where the way out did,
// whatever the way out's own drift; revisits: how many frames it counts.
struct TrajectorySplit {
  double way_out_m = 0, way_back_m = 0, revisit_m = 0;
  size_t revisits = 0;
};
TrajectorySplit splitTrajectoryError(const BenchRun& run, const std::vector<size_t>& frames, const Trajectory& truth,
                                     size_t way_out, size_t stride = 1);

// Duplicated surface at the revisit: for each surfel created on the way back (creation frame >=
// way_out) with a surfel of the way out within 5 cm whose normal agrees within 45 degrees, the
// distance to that surfel's plane. Sorted; one surface gives millimetres, a second copy offset by
// the drift gives the drift. At most max_queries surfels of the way back are sampled (evenly).
std::vector<double> revisitSurfaceDistances(const SurfelMap& map, uint32_t way_out, size_t max_queries = 50000);

}  // namespace vklabel::cli
