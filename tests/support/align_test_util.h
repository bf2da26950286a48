#pragma once
// Helpers of the alignment and GUI tests: pose errors, the real YCB-Video frame, clicks on visible surface.
#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/align/model.h"
#include "core/io/image_io.h"
#include "core/types/error.h"
#include "core/types/frame.h"

namespace vklabel::test {

struct PoseError {
  double translation_m = 0.0;
  double rotation_deg = 0.0;
};

inline PoseError poseError(const Eigen::Isometry3d& est, const Eigen::Isometry3d& gt) {
  const Eigen::Isometry3d d = gt.inverse() * est;
  return {(est.translation() - gt.translation()).norm(), Eigen::AngleAxisd(d.linear()).angle() * 180.0 / M_PI};
}

struct YcbvObject {
  std::string name;
  int class_id = 0;
  Eigen::Isometry3d T_camera_object;  // YCB-Video model frame -> camera
};

struct YcbvFrame {
  Frame frame;  // metric depth, colour, intrinsics
  std::vector<YcbvObject> objects;
};

// ycbv-frames/000001: depth / depth_units_per_metre, K and poses from meta.json.
inline YcbvFrame loadYcbvFrame(const std::filesystem::path& dir, const std::string& id) {
  YcbvFrame f;
  std::ifstream in(dir / (id + "-meta.json"));
  const nlohmann::json meta = nlohmann::json::parse(in);
  const auto& K = meta["K"];
  Intrinsics& k = f.frame.intrinsics;
  k.width = meta["width"].get<int>();
  k.height = meta["height"].get<int>();
  k.fx = K[0][0].get<double>(), k.cx = K[0][2].get<double>();
  k.fy = K[1][1].get<double>(), k.cy = K[1][2].get<double>();
  const double scale = meta["depth_units_per_metre"].get<double>();
  const ImageU16 raw = io::readPngU16((dir / (id + "-depth.png")).string());
  f.frame.depth = ImageF32(raw.width, raw.height);
  for (size_t i = 0; i < raw.data.size(); ++i) f.frame.depth.data[i] = float(raw.data[i] / scale);
  f.frame.color = io::readPngRgb8((dir / (id + "-color.png")).string());
  for (const auto& o : meta["objects"]) {
    YcbvObject obj;
    obj.name = o["name"].get<std::string>();
    obj.class_id = o["class_id"].get<int>();
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) M(r, c) = o["T_camera_object"][r][c].get<double>();
    obj.T_camera_object = Eigen::Isometry3d(M);
    f.objects.push_back(obj);
  }
  return f;
}

inline std::vector<Eigen::Vector3d> readXyz(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<Eigen::Vector3d> pts;
  double x, y, z;
  while (in >> x >> y >> z) pts.emplace_back(x, y, z);
  return pts;
}

// Model samples a camera at `eye` (object frame) sees: facing it. `unoccluded` filters further.
template <typename Pred>
std::vector<uint32_t> facingSamples(const align::ModelCloud& model, const Eigen::Vector3d& eye, Pred unoccluded) {
  std::vector<uint32_t> out;
  for (size_t i = 0; i < model.samples.size(); ++i) {
    const Eigen::Vector3d p = model.samples[i].position.cast<double>();
    const Eigen::Vector3d ray = (eye - p).normalized();
    if (model.samples[i].normal.cast<double>().dot(ray) > 0.3 && unoccluded(p)) out.push_back(uint32_t(i));
  }
  return out;
}

// Three of `candidates` far apart (the largest triangle of a few random draws), as a person
// would click them.
inline std::vector<Eigen::Vector3d> spreadTriple(const align::ModelCloud& model,
                                                 const std::vector<uint32_t>& candidates, std::mt19937& rng) {
  VKL_CHECK(candidates.size() >= 3) << "too few visible samples to click";
  std::uniform_int_distribution<size_t> pick(0, candidates.size() - 1);
  std::vector<Eigen::Vector3d> best;
  double best_area = -1;
  for (int t = 0; t < 200; ++t) {
    std::vector<Eigen::Vector3d> p;
    for (int k = 0; k < 3; ++k) p.push_back(model.samples[candidates[pick(rng)]].position.cast<double>());
    const double area = (p[1] - p[0]).cross(p[2] - p[0]).norm();
    if (area > best_area) best_area = area, best = p;
  }
  return best;
}

// A random offset of length up to r, uniform in the ball.
inline Eigen::Vector3d ballNoise(std::mt19937& rng, double r) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector3d v;
  do v = Eigen::Vector3d(u(rng), u(rng), u(rng));
  while (v.norm() > 1.0);
  return r * v;
}

}  // namespace vklabel::test
