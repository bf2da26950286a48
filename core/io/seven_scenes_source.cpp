// Microsoft 7-Scenes folder: frame-NNNNNN.{color.jpg,depth.png,pose.txt}; depth in mm; 30 Hz.
#include <algorithm>
#include <filesystem>

#include "core/io/detail/sources.h"
#include "core/io/trajectory_io.h"
#include "core/types/error.h"

namespace vklabel::io::detail {

namespace fs = std::filesystem;

std::unique_ptr<FrameSource> openSevenScenes(const std::string& folder, const LogOptions& options) {
  const fs::path dir(folder);
  // (frame number, its digits as written) for every frame-<digits>.depth.png.
  std::vector<std::pair<long, std::string>> numbers;
  size_t poses = 0;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  VKL_CHECK(!ec) << folder << ": cannot list: " << ec.message();
  for (const auto& e : it) {
    const std::string name = e.path().filename().string();
    if (!name.starts_with("frame-")) continue;
    if (name.ends_with(".pose.txt")) ++poses;
    if (!name.ends_with(".depth.png")) continue;
    const std::string digits = name.substr(6, name.size() - 6 - 10);
    const auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
    VKL_CHECK(!digits.empty() && digits.size() <= 9 &&
              std::all_of(digits.begin(), digits.end(), is_digit))
        << (dir / name).string() << ": expected frame-<number>.depth.png";
    numbers.emplace_back(std::stol(digits), digits);
  }
  std::sort(numbers.begin(), numbers.end());
  // Frame i is at i / fps, so a gap would silently shift every later timestamp: refuse it.
  for (size_t i = 0; i < numbers.size(); ++i)
    VKL_CHECK(numbers[i].first == long(i))
        << folder << ": frame numbering must run 0, 1, 2, ... without gaps; frame " << i
        << " is missing (next is frame-" << numbers[i].second << ".depth.png)";

  CameraModel defaults;
  defaults.intrinsics = Intrinsics{640, 480, 585.0, 585.0, 320.0, 240.0};
  defaults.depth_units_per_metre = 1000.0;
  defaults.fps = 30.0;
  defaults.color_registered = false;  // the dataset's caveat: colour and depth from two cameras
  ResolvedCamera camera = resolveCamera(
      folder, defaults, "format default (7-Scenes Kinect)",
      {(dir / "camera.yaml").string(), (dir / "camera.json").string(),
       (dir / "camera-intrinsics.txt").string()},
      options);

  std::vector<ImagePair> frames;
  frames.reserve(numbers.size());
  for (const auto& [n, digits] : numbers) {
    const fs::path stem = dir / ("frame-" + digits);
    ImagePair p{double(n) / camera.model.fps, stem.string() + ".depth.png",
                stem.string() + ".color.jpg"};
    if (!fs::exists(p.color) && fs::exists(stem.string() + ".color.png"))
      p.color = stem.string() + ".color.png";
    VKL_CHECK(fs::exists(p.color)) << p.color << ": no such file (colour of frame " << n << ")";
    frames.push_back(std::move(p));
  }

  std::optional<Trajectory> gt;
  if (poses > 0) {
    VKL_CHECK(poses == frames.size()) << folder << ": " << poses << " pose files for "
                                      << frames.size() << " frames (need one per frame or none)";
    gt = readSevenScenesPoses(folder, camera.model.fps);
  }
  return std::make_unique<ImageListSource>(LogFormat::SevenScenes, folder, std::move(frames),
                                           std::move(camera), std::move(gt));
}

}  // namespace vklabel::io::detail
