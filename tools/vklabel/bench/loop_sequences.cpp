#include "tools/vklabel/bench/loop_sequences.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

#include "core/eval/trajectory_metrics.h"
#include "core/io/sequence_view.h"
#include "core/types/error.h"

namespace vklabel::cli {

namespace {

struct Preset {
  const char* name;
  const char* frames;
};
// 7-Scenes redkitchen seq-01 has 500 frames; the kidnap goes on forward from frame 40 so that the
// way after the jump has surface seen before.
constexpr Preset kPresets[] = {
    {"there-and-back", "0-499,499-0"}, {"jump-back", "0-300,120-0"}, {"kidnap", "0-300,40-140"}};

}  // namespace

const char* loopSequencePresets() {
  return "there-and-back (0-499,499-0), jump-back (0-300,120-0), kidnap (0-300,40-140)";
}

std::vector<size_t> loopSequenceFrames(const std::string& s) {
  for (const Preset& p : kPresets)
    if (s == p.name) return io::parseFrameList(p.frames);
  VKL_CHECK(!s.empty() && std::isdigit(static_cast<unsigned char>(s[0])))
      << "--sequence '" << s << "': not a preset (" << loopSequencePresets() << ") or a frame list (e.g. 0-300,120-0)";
  return io::parseFrameList(s);
}

size_t wayOutLength(const std::vector<size_t>& f, size_t stride) {
  size_t n = 1;
  while (n < f.size() && f[n] == f[n - 1] + stride) ++n;
  return n;
}

PoseError poseError(const Eigen::Isometry3d& G0, const Eigen::Isometry3d& G, const Eigen::Isometry3d& T) {
  const Eigen::Isometry3d E = (G0.inverse() * G).inverse() * T;
  return {E.translation().norm(), eval::rotationAngle(E.linear()) * 180.0 / M_PI};
}

namespace {

// Truth per sequence position (the view's ground truth is stamped k / fps, one per frame).
std::vector<Eigen::Isometry3d> truthPerFrame(const BenchRun& run, const Trajectory& truth) {
  VKL_CHECK(truth.size() == run.results.size())
      << "bench loop: the sequence has " << truth.size() << " ground-truth poses for " << run.results.size()
      << " frames (every frame of the log needs its pose)";
  std::vector<Eigen::Isometry3d> g;
  for (const StampedPose& p : truth.poses) g.push_back(p.T_world_camera);
  return g;
}

// Sequence positions of the first play of each log frame, filled as the sequence goes.
class FirstVisits {
 public:
  explicit FirstVisits(size_t reach) : reach_(reach) {}
  void add(size_t frame, size_t position) { first_.emplace(frame, position); }
  // The first visit to the log frame nearest `frame` (at most reach away), if one was played.
  std::optional<size_t> nearest(size_t frame) const {
    auto find = [&](size_t f) -> std::optional<size_t> {
      const auto it = first_.find(f);
      return it == first_.end() ? std::nullopt : std::optional<size_t>(it->second);
    };
    for (size_t d = 0; d <= reach_; ++d) {
      if (d <= frame)
        if (const auto v = find(frame - d)) return v;
      if (d > 0)
        if (const auto v = find(frame + d)) return v;
    }
    return std::nullopt;
  }

 private:
  size_t reach_;
  std::unordered_map<size_t, size_t> first_;
};

}  // namespace

std::vector<EventCheck> checkLoopEvents(const BenchRun& run, const std::vector<size_t>& frames,
                                        const Trajectory& truth, size_t stride, double tol_m, double tol_deg) {
  const std::vector<Eigen::Isometry3d> G = truthPerFrame(run, truth);
  FirstVisits first_visits(stride);
  std::vector<EventCheck> out;
  for (size_t k = 0; k < run.results.size(); ++k) {
    const fusion::FrameResult& r = run.results[k];
    const std::optional<size_t> earlier = first_visits.nearest(frames[k]);
    first_visits.add(frames[k], k);
    if (r.loop.kind == fusion::LoopKind::None) continue;
    EventCheck c;
    c.frame = int(k);
    c.kind = fusion::loopKindName(r.loop.kind);
    c.deformed = r.loop.deformed;
    c.after = poseError(G[0], G[k], r.T_world_camera);
    // The first visit's pose as tracked then: the map there was built around it.
    const size_t v = earlier.value_or(k);  // a frame not seen before: its own pose
    c.reference = poseError(G[0], G[v], run.results[v].T_world_camera);
    if (r.loop.kind != fusion::LoopKind::Relocalisation) {
      const PoseError before = poseError(G[0], G[k], r.loop.correction.inverse() * r.T_world_camera);
      c.reference.m = std::max(c.reference.m, before.m), c.reference.deg = std::max(c.reference.deg, before.deg);
    }
    c.wrong = c.after.m > c.reference.m + tol_m || c.after.deg > c.reference.deg + tol_deg;
    out.push_back(c);
  }
  return out;
}

std::vector<JumpRecovery> jumpRecoveries(const BenchRun& run, const std::vector<size_t>& frames,
                                         const Trajectory& truth, size_t stride) {
  const std::vector<Eigen::Isometry3d> G = truthPerFrame(run, truth);
  std::vector<JumpRecovery> out;
  for (size_t k = 1; k < frames.size(); ++k) {
    const long d = long(frames[k]) - long(frames[k - 1]);
    if (std::abs(d) <= long(stride)) continue;
    JumpRecovery j;
    j.at = int(k);
    for (size_t i = k; i < run.results.size(); ++i) {
      const fusion::FrameResult& r = run.results[i];
      if (r.loop.kind != fusion::LoopKind::None) {
        j.frames = int(i - k);
        break;
      }
      if (r.status != fusion::TrackingStatus::Lost && poseError(G[0], G[i], r.T_world_camera).m > 0.1) ++j.fused_wrong;
    }
    out.push_back(j);
  }
  return out;
}

TrajectorySplit splitTrajectoryError(const BenchRun& run, const std::vector<size_t>& frames, const Trajectory& truth,
                                     size_t way_out, size_t stride) {
  const std::vector<Eigen::Isometry3d> G = truthPerFrame(run, truth);
  TrajectorySplit out;
  const eval::AteResult ate = eval::computeAte(truth, run.trajectory);
  auto rms = [](double sum, size_t n) { return n ? std::sqrt(sum / double(n)) : 0.0; };
  double sum[2] = {0, 0};
  size_t n[2] = {0, 0};
  for (size_t i = 0; i < ate.pairs.size(); ++i) {
    const int back = ate.pairs[i].est >= way_out;
    sum[back] += ate.errors[i] * ate.errors[i], ++n[back];
  }
  out.way_out_m = rms(sum[0], n[0]), out.way_back_m = rms(sum[1], n[1]);
  FirstVisits first_visits(stride);
  double revisit = 0;
  size_t revisits = 0;
  const auto& poses = run.trajectory.poses;
  for (size_t k = 0; k < frames.size() && k < poses.size(); ++k) {
    const std::optional<size_t> earlier = first_visits.nearest(frames[k]);
    first_visits.add(frames[k], k);
    if (!earlier || k < way_out) continue;
    const size_t v = *earlier;
    const Eigen::Isometry3d want = G[v].inverse() * G[k];
    const Eigen::Isometry3d got = poses[v].T_world_camera.inverse() * poses[k].T_world_camera;
    revisit += (want.inverse() * got).translation().squaredNorm(), ++revisits;
  }
  out.revisit_m = rms(revisit, revisits);
  out.revisits = revisits;
  return out;
}

std::vector<double> revisitSurfaceDistances(const SurfelMap& map, uint32_t way_out, size_t max_queries) {
  constexpr double kCell = 0.05, kAngleCos = 0.7071;
  auto key = [&](const Eigen::Vector3f& p) {
    const auto c = [&](float x) { return int64_t(std::floor(double(x) / kCell)) & 0x1fffff; };
    return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
  };
  std::unordered_map<int64_t, std::vector<uint32_t>> grid;
  std::vector<uint32_t> back;
  for (uint32_t i = 0; i < map.surfels.size(); ++i)
    (map.surfels[i].init_time < way_out ? grid[key(map.surfels[i].position)] : back).push_back(i);
  std::vector<double> out;
  const size_t step = std::max<size_t>(1, back.size() / std::max<size_t>(1, max_queries));
  for (size_t q = 0; q < back.size(); q += step) {
    const SurfelPoint& s = map.surfels[back[q]];
    double best = kCell * kCell, dist = -1;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(key(s.position + Eigen::Vector3f(dx, dy, dz) * float(kCell)));
          if (it == grid.end()) continue;
          for (uint32_t j : it->second) {
            const SurfelPoint& o = map.surfels[j];
            const Eigen::Vector3d d = (s.position - o.position).cast<double>();
            if (d.squaredNorm() >= best || s.normal.dot(o.normal) < kAngleCos) continue;
            best = d.squaredNorm();
            dist = std::abs(d.dot(o.normal.cast<double>()));
          }
        }
    if (dist >= 0) out.push_back(dist);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace vklabel::cli
