#include "core/fusion/detail/fuse_output.h"

#include <cmath>
#include <filesystem>

#include "core/fusion/fusion_engine.h"
#include "core/io/files.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"

namespace vklabel::fusion::detail {

namespace fs = std::filesystem;

namespace {

// Below this share of valid depth pixels a frame is not taken to start the map: the few surfels
// it would make leave every later frame nothing to track against.
constexpr double kMinStartDepthFraction = 0.01;

}  // namespace

void checkSceneFile(const std::string& scene_folder) {
  std::error_code ec;
  if (fs::exists(fs::path(scene_folder) / "scene.yaml", ec)) scene::loadScene(scene_folder);
}

bool canStartMap(const Frame& frame) {
  size_t valid = 0;
  for (const float d : frame.depth.data) valid += std::isfinite(d) && d > 0;
  return frame.depth.pixels() > 0 && double(valid) >= kMinStartDepthFraction * double(frame.depth.pixels());
}

void writeScene(io::Generation& generation, const FuseOutputs& files) {
  const fs::path folder(generation.folder());
  io::writeTumTrajectory(generation.path("trajectory.txt"), files.trajectory);
  io::writeFileAtomic(generation.path("fusion_log.csv"), files.fusion_log_csv.data(), files.fusion_log_csv.size());
  writeSurfelPly(generation.path("map.ply"), files.map);

  scene::Scene s;
  std::error_code ec;
  if (fs::exists(folder / "scene.yaml", ec)) s = scene::loadScene(folder.string());
  s.folder = folder.string();
  s.files.log = fs::absolute(files.log).lexically_normal().string();
  s.files.trajectory = "trajectory.txt";
  if (!files.library.empty()) s.files.library = fs::absolute(files.library).lexically_normal().string();
  scene::saveScene(s, generation);
  generation.commit();
}

}  // namespace vklabel::fusion::detail
