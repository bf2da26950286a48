#include "tools/vklabel/log_options.h"

namespace vklabel::cli {

namespace {
template <typename T>
void addOverride(CLI::App& cmd, const char* flag, std::optional<T>& target, const char* help) {
  // CLI11 2.1 cannot bind std::optional directly.
  cmd.add_option_function<T>(flag, [&target](const T& v) { target = v; }, help)
      ->group("Camera (overrides the log's camera file or format default)");
}
}  // namespace

void addLogOptions(CLI::App& cmd, io::LogOptions& options) {
  cmd.add_option("--camera", options.camera_file,
                 "Camera file (.yaml/.json, Open3D intrinsic .json, or 7-Scenes K .txt) instead "
                 "of the one beside the log")
      ->group("Camera (overrides the log's camera file or format default)");
  addOverride(cmd, "--width", options.width, "Image width in pixels");
  addOverride(cmd, "--height", options.height, "Image height in pixels");
  addOverride(cmd, "--fx", options.fx, "Focal length x in pixels");
  addOverride(cmd, "--fy", options.fy, "Focal length y in pixels");
  addOverride(cmd, "--cx", options.cx, "Principal point x in pixels (pixel centres at integers)");
  addOverride(cmd, "--cy", options.cy, "Principal point y in pixels");
  addOverride(cmd, "--depth-scale", options.depth_units_per_metre,
              "Stored depth units per metre (1000 = millimetres, TUM: 5000)");
  addOverride(cmd, "--fps", options.fps, "Frame rate for logs without timestamps");
}

}  // namespace vklabel::cli
