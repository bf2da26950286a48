#include "core/align/pick.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/align/cloud.h"
#include "core/io/frame_source.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "core/types/error.h"

namespace vklabel::align {

PixelPick pickPixel(const Frame& frame, const Eigen::Isometry3d& T_world_camera, const Eigen::Vector2d& pixel,
                    const PickOptions& o) {
  const ImageF32& depth = frame.depth;
  const Intrinsics& K = frame.intrinsics;
  const auto name = [&] {
    std::ostringstream s;
    s << "frame " << frame.index << ", pixel " << pixel.x() << "," << pixel.y();
    return s.str();
  };
  VKL_CHECK(pixel.allFinite() && pixel.x() > -0.5 && pixel.y() > -0.5 && pixel.x() < depth.width - 0.5 &&
            pixel.y() < depth.height - 0.5)
      << name() << ": outside the " << depth.width << "x" << depth.height
      << " image (u from 0 to " << depth.width - 1 << ", v from 0 to " << depth.height - 1 << ")";
  const auto valid = [&](int u, int v) {
    const float d = depth.at(u, v);
    return std::isfinite(d) && d >= o.min_depth_m && d <= o.max_depth_m;
  };
  const int u0 = int(std::lround(pixel.x())), v0 = int(std::lround(pixel.y())), r = o.window_radius_px;
  std::vector<float> window;
  for (int v = std::max(0, v0 - r); v <= std::min(depth.height - 1, v0 + r); ++v)
    for (int u = std::max(0, u0 - r); u <= std::min(depth.width - 1, u0 + r); ++u)
      if (valid(u, v)) window.push_back(depth.at(u, v));
  if (window.empty()) {
    long best = std::numeric_limits<long>::max();
    int bu = -1, bv = -1;
    for (int v = 0; v < depth.height; ++v)
      for (int u = 0; u < depth.width; ++u) {
        const long d2 = long(u - u0) * (u - u0) + long(v - v0) * (v - v0);
        if (d2 < best && valid(u, v)) best = d2, bu = u, bv = v;
      }
    VKL_CHECK(bu >= 0) << name() << ": the frame has no valid depth at all";
    VKL_FAIL() << name() << ": no valid depth within " << r << " pixels (the sensor measured nothing there); "
                << "the nearest pixel with depth is " << bu << "," << bv;
  }
  std::nth_element(window.begin(), window.begin() + long(window.size() / 2), window.end());
  PixelPick p;
  p.pixel = pixel;
  p.depth_m = window[window.size() / 2];
  p.valid_depths = int(window.size());
  p.p_camera = Eigen::Vector3d((pixel.x() - K.cx) / K.fx * p.depth_m, (pixel.y() - K.cy) / K.fy * p.depth_m, p.depth_m);
  p.p_world = T_world_camera * p.p_camera;
  return p;
}

std::vector<PixelPick> pickScenePixels(const scene::Scene& scene, int frame_index,
                                       const std::vector<Eigen::Vector2d>& pixels, const PickOptions& o) {
  VKL_CHECK(!pixels.empty()) << "pick: no pixels given (--pixel u,v)";
  io::LogOptions log_options;
  log_options.camera_file = scene.path(scene.files.camera);
  const auto log = io::openLog(scene.path(scene.files.log), log_options);
  VKL_CHECK(frame_index >= 0 && size_t(frame_index) < log->size())
      << scene.folder << ": --frame " << frame_index << " is outside the log's frames 0.." << log->size() - 1;
  const std::string traj_path = scene.path(scene.files.trajectory);
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  if (!traj_path.empty() && std::filesystem::exists(traj_path))
    T_world_camera = poseOfFrame(io::readTrajectory(traj_path), *log, size_t(frame_index), traj_path);
  else
    VKL_CHECK(frame_index == 0) << scene.folder << ": no " << scene.files.trajectory
                                << " yet (run 'vklabel fuse'), so only frame 0 (the world frame) has a pose";
  const Frame frame = log->read(size_t(frame_index));
  std::vector<PixelPick> picks;
  for (const Eigen::Vector2d& px : pixels) picks.push_back(pickPixel(frame, T_world_camera, px, o));
  return picks;
}

namespace {

// N numbers separated by commas or spaces; the error says what `text` should have been.
template <int N>
Eigen::Matrix<double, N, 1> parseNumbers(const std::string& text, const std::string& what, const char* expected) {
  std::string t = text;
  std::replace(t.begin(), t.end(), ',', ' ');
  std::istringstream in(t);
  Eigen::Matrix<double, N, 1> v;
  for (int k = 0; k < N; ++k) in >> v[k];
  std::string rest;
  VKL_CHECK(in && !(in >> rest) && v.allFinite()) << what << ": '" << text << "' is not " << expected;
  return v;
}

// ';'-separated items of `parse`; blank items are skipped.
template <typename Parse>
auto parseList(const std::string& text, const std::string& what, Parse parse) {
  std::vector<decltype(parse(text, what))> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ';'))
    if (item.find_first_not_of(" \t") != std::string::npos) out.push_back(parse(item, what));
  return out;
}

}  // namespace

Eigen::Vector2d parsePixel(const std::string& text, const std::string& what) {
  return parseNumbers<2>(text, what, "a pixel u,v (column, row; pixel centres at integers)");
}

std::vector<Eigen::Vector2d> parsePixels(const std::string& text, const std::string& what) {
  return parseList(text, what, parsePixel);
}

Eigen::Vector3d parsePoint(const std::string& text, const std::string& what) {
  return parseNumbers<3>(text, what, "a point x,y,z (metres)");
}

std::vector<Eigen::Vector3d> parsePoints(const std::string& text, const std::string& what) {
  return parseList(text, what, parsePoint);
}

}  // namespace vklabel::align
