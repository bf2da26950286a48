// TUM RGB-D folder: rgb.txt + depth.txt (+ groundtruth.txt), depth PNG / 5000.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <tuple>

#include "core/io/detail/sources.h"
#include "core/io/text_parse.h"
#include "core/io/trajectory_io.h"
#include "core/types/error.h"

namespace vklabel::io::detail {

namespace fs = std::filesystem;

std::vector<StampedFile> readTumFileList(const std::string& path) {
  std::vector<StampedFile> out;
  std::set<double> seen;
  forEachListLine(path, [&](const std::vector<std::string>& tokens, int lineno, const std::string& line) {
    const auto t = tokens.size() == 2 ? parseDouble(tokens[0]) : std::nullopt;
    VKL_CHECK(t && std::isfinite(*t))
        << path << ":" << lineno << ": expected 'timestamp filename', got '" << trim(line) << "'";
    VKL_CHECK(seen.insert(*t).second) << path << ":" << lineno << ": duplicate timestamp " << tokens[0];
    out.push_back({*t, tokens[1]});
  });
  return out;
}

std::vector<std::pair<size_t, size_t>> associateTimestamps(const std::vector<double>& rgb,
                                                           const std::vector<double>& depth,
                                                           double max_difference) {
  // Candidate pairs via a sorted depth index, instead of associate.py's all-pairs loop.
  std::vector<size_t> by_time(depth.size());
  for (size_t i = 0; i < depth.size(); ++i) by_time[i] = i;
  std::sort(by_time.begin(), by_time.end(),
            [&](size_t a, size_t b) { return depth[a] < depth[b]; });
  struct Candidate {
    double diff, t_rgb, t_depth;
    size_t i_rgb, i_depth;
  };
  std::vector<Candidate> candidates;
  for (size_t i = 0; i < rgb.size(); ++i) {
    const double a = rgb[i];
    auto it = std::lower_bound(by_time.begin(), by_time.end(), a - max_difference,
                               [&](size_t k, double t) { return depth[k] < t; });
    for (; it != by_time.end() && depth[*it] <= a + max_difference; ++it) {
      const double diff = std::abs(a - depth[*it]);
      if (diff < max_difference) candidates.push_back({diff, a, depth[*it], i, *it});
    }
  }
  // associate.py sorts (diff, a, b) tuples; same order here.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return std::tie(x.diff, x.t_rgb, x.t_depth) < std::tie(y.diff, y.t_rgb, y.t_depth);
  });
  std::vector<bool> rgb_used(rgb.size()), depth_used(depth.size());
  std::vector<std::pair<size_t, size_t>> matches;
  for (const Candidate& c : candidates) {
    if (rgb_used[c.i_rgb] || depth_used[c.i_depth]) continue;
    rgb_used[c.i_rgb] = depth_used[c.i_depth] = true;
    matches.emplace_back(c.i_rgb, c.i_depth);
  }
  std::sort(matches.begin(), matches.end(),
            [&](const auto& x, const auto& y) { return depth[x.second] < depth[y.second]; });
  return matches;
}

std::unique_ptr<FrameSource> openTum(const std::string& folder, const LogOptions& options) {
  const fs::path dir(folder);
  const auto rgb = readTumFileList((dir / "rgb.txt").string());
  const auto depth = readTumFileList((dir / "depth.txt").string());
  std::vector<double> t_rgb, t_depth;
  for (const auto& s : rgb) t_rgb.push_back(s.timestamp);
  for (const auto& s : depth) t_depth.push_back(s.timestamp);
  const auto matches = associateTimestamps(t_rgb, t_depth);
  VKL_CHECK(!matches.empty()) << folder << ": no rgb.txt / depth.txt entries within 0.02 s of "
                              << "each other (" << rgb.size() << " rgb, " << depth.size()
                              << " depth)";
  std::vector<ImagePair> frames;
  frames.reserve(matches.size());
  for (const auto& [ir, id] : matches)
    frames.push_back({depth[id].timestamp, (dir / depth[id].file).string(),
                      (dir / rgb[ir].file).string()});

  // TUM's ROS default intrinsics for the Kinect; the per-sequence calibrations are not in the
  // folder, so a camera file (or --fx..) gives them.
  CameraModel defaults;
  defaults.intrinsics = Intrinsics{640, 480, 525.0, 525.0, 319.5, 239.5};
  defaults.depth_units_per_metre = 5000.0;
  defaults.fps = 30.0;
  ResolvedCamera camera =
      resolveCamera(folder, defaults, "format default (TUM ROS defaults)",
                    {(dir / "camera.yaml").string(), (dir / "camera.json").string()}, options);

  std::optional<Trajectory> gt;
  if (const fs::path g = dir / "groundtruth.txt"; fs::exists(g)) gt = readTumTrajectory(g.string());
  return std::make_unique<ImageListSource>(LogFormat::Tum, folder, std::move(frames),
                                           std::move(camera), std::move(gt));
}

}  // namespace vklabel::io::detail
