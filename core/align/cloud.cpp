#include "core/align/cloud.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/align/model.h"
#include "core/align/table.h"
#include "core/io/frame_source.h"
#include "core/io/ply.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "core/types/error.h"

namespace vklabel::align {

namespace fs = std::filesystem;

namespace {

SceneCloud meshCloud(const std::string& path, const io::PlyData& ply, double spacing_m) {
  Mesh mesh;
  mesh.name = path;
  mesh.positions = ply.positions;
  mesh.colors = ply.colors;
  mesh.triangles = ply.triangles;
  const ModelCloud samples = makeModelCloud(mesh, spacing_m);
  SceneCloud cloud;
  for (const SurfacePoint& p : samples.samples) {
    cloud.positions.push_back(p.position);
    cloud.normals.push_back(p.normal);
  }
  cloud.colors = samples.colors;
  return cloud;
}

}  // namespace

SceneCloud loadPlyCloud(const std::string& path, std::optional<double> min_confidence, double mesh_spacing_m) {
  const io::PlyData ply = io::readPly(path);
  if (!ply.triangles.empty()) {
    VKL_CHECK(!min_confidence) << path << ": a triangle mesh has no confidences; drop --min-confidence";
    return meshCloud(path, ply, mesh_spacing_m);
  }
  static constexpr const char* kNeeded[] = {"x", "y", "z", "nx", "ny", "nz"};
  for (const char* name : kNeeded)
    VKL_CHECK(ply.hasVertexProperty(name)) << path << ": vertex has no '" << name
                                           << "' property (a scene cloud needs x y z nx ny nz)";
  const bool has_color = ply.hasVertexProperty("red") && ply.hasVertexProperty("green") && ply.hasVertexProperty("blue");
  const io::PlyScalar* confidence = ply.scalar("confidence");
  const io::PlyScalar* radius = ply.scalar("radius");
  VKL_CHECK(!min_confidence || confidence)
      << path << ": a confidence threshold was given but the vertices have no 'confidence' property";

  SceneCloud cloud;
  const size_t n = ply.positions.size();
  cloud.positions.reserve(n);
  cloud.normals.reserve(n);
  if (has_color) cloud.colors.reserve(n);
  if (confidence) cloud.confidences.reserve(n);
  if (radius) cloud.radii.reserve(n);
  for (size_t row = 0; row < n; ++row) {
    const Eigen::Vector3f& p = ply.positions[row];
    const Eigen::Vector3f& normal = ply.normals[row];
    for (int k = 0; k < 6; ++k)
      VKL_CHECK(std::isfinite(k < 3 ? p[k] : normal[k - 3])) << path << ": vertex " << row << ": non-finite " << kNeeded[k];
    if (min_confidence && confidence->values[row] < *min_confidence) continue;
    const float len = normal.norm();
    if (!(len > 1e-6f)) continue;  // surfels without a normal carry no surface
    cloud.positions.push_back(p);
    cloud.normals.push_back(normal / len);
    if (has_color) cloud.colors.push_back(ply.colors[row].cwiseMax(0.0f).cwiseMin(1.0f));
    if (confidence) cloud.confidences.push_back(confidence->values[row]);
    if (radius) {
      const float r = radius->values[row];
      VKL_CHECK(std::isfinite(r) && r >= 0.0f) << path << ": vertex " << row << ": radius " << r << " is not a length";
      cloud.radii.push_back(r);
    }
  }
  return cloud;
}

void writePlyCloud(const std::string& path, const SceneCloud& cloud, const std::vector<float>* confidence) {
  VKL_CHECK(!confidence || confidence->size() == cloud.size())
      << path << ": " << confidence->size() << " confidences for " << cloud.size() << " points";
  io::PlyData ply;
  ply.positions = cloud.positions;
  ply.normals = cloud.normals;
  ply.colors = cloud.colors.empty() ? std::vector<Eigen::Vector3f>(cloud.size(), Eigen::Vector3f::Constant(0.5f))
                                    : cloud.colors;
  if (confidence) ply.scalars.push_back({.name = "confidence", .values = *confidence});
  io::writePly(path, ply, {.comment = "vklabel scene cloud"});
}

// ---------------------------------------------------------------------------------------------

SceneCloud cloudFromDepth(const Frame& frame, const Eigen::Isometry3d& T_world_camera, const DepthCloudOptions& o) {
  const ImageF32& depth = frame.depth;
  const Intrinsics& K = frame.intrinsics;
  VKL_CHECK(depth.width == K.width && depth.height == K.height)
      << "frame " << frame.index << ": depth is " << depth.width << "x" << depth.height << " but the camera is "
      << K.width << "x" << K.height;
  VKL_CHECK(o.stride >= 1) << "cloudFromDepth: stride must be >= 1";
  const bool has_color = frame.color.width == depth.width && frame.color.height == depth.height;
  const int s = o.stride;
  const auto valid = [&](int u, int v) {
    if (u < 0 || v < 0 || u >= depth.width || v >= depth.height) return false;
    const float d = depth.at(u, v);
    return d >= o.min_depth_m && d <= o.max_depth_m;
  };
  const auto point = [&](int u, int v) {
    const double d = depth.at(u, v);
    return Eigen::Vector3d((u - K.cx) / K.fx * d, (v - K.cy) / K.fy * d, d);
  };
  const double cos_max_incidence = std::cos(o.max_incidence_deg * M_PI / 180.0);
  SceneCloud cloud;
  cloud.viewpoints.push_back(T_world_camera.translation());
  const Eigen::Matrix3d R = T_world_camera.linear();
  for (int v = 0; v < depth.height; v += s)
    for (int u = 0; u < depth.width; u += s) {
      if (!valid(u, v)) continue;
      const double tol = o.edge_fraction * depth.at(u, v);
      const Eigen::Vector3d p = point(u, v);
      // Tangent along one image axis from the neighbours on the same surface.
      const auto tangent = [&](int du, int dv, Eigen::Vector3d& t) {
        const bool a = valid(u + du, v + dv) && std::abs(depth.at(u + du, v + dv) - depth.at(u, v)) <= tol;
        const bool b = valid(u - du, v - dv) && std::abs(depth.at(u - du, v - dv) - depth.at(u, v)) <= tol;
        if (!a && !b) return false;
        t = (a ? point(u + du, v + dv) : p) - (b ? point(u - du, v - dv) : p);
        return true;
      };
      Eigen::Vector3d tu, tv;
      if (!tangent(s, 0, tu) || !tangent(0, s, tv)) continue;
      Eigen::Vector3d n = tu.cross(tv);
      const double len = n.norm();
      if (!(len > 0)) continue;
      n /= len;
      if (n.dot(p) > 0) n = -n;  // face the camera
      if (-n.dot(p) < cos_max_incidence * p.norm()) continue;
      cloud.positions.push_back((T_world_camera * p).cast<float>());
      cloud.normals.push_back((R * n).cast<float>());
      if (has_color)
        cloud.colors.emplace_back(frame.color.at(u, v, 0) / 255.0f, frame.color.at(u, v, 1) / 255.0f,
                                  frame.color.at(u, v, 2) / 255.0f);
    }
  return cloud;
}

SceneCloud voxelDownsample(const SceneCloud& cloud, double voxel_m) {
  VKL_CHECK(voxel_m > 0 && std::isfinite(voxel_m)) << "voxel size must be a positive number of metres, got " << voxel_m;
  // Sort by packed voxel key (21 bits per axis: +-1 km at 1 mm), then average each run: faster
  // than hashing for the million points of a few merged frames.
  std::vector<std::pair<uint64_t, uint32_t>> keyed(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d v = (cloud.positions[i].cast<double>() / voxel_m).array().floor();
    uint64_t key = 0;
    for (int k = 0; k < 3; ++k) key = (key << 21) | (uint64_t(int64_t(v[k]) + (1 << 20)) & ((1u << 21) - 1));
    keyed[i] = {key, uint32_t(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  const bool has_color = !cloud.colors.empty();
  SceneCloud out;
  out.viewpoints = cloud.viewpoints;
  for (size_t b = 0; b < keyed.size();) {
    size_t e = b;
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
    for (; e < keyed.size() && keyed[e].first == keyed[b].first; ++e) {
      const uint32_t i = keyed[e].second;
      p += cloud.positions[i].cast<double>();
      n += cloud.normals[i].cast<double>();
      if (has_color) c += cloud.colors[i].cast<double>();
    }
    const double count = double(e - b);
    b = e;
    if (!(n.norm() > 1e-9)) continue;  // opposite normals cancelled: a thin sheet seen from both sides
    out.positions.push_back((p / count).cast<float>());
    out.normals.push_back(n.normalized().cast<float>());
    if (has_color) out.colors.push_back((c / count).cast<float>());
  }
  return out;
}

SceneCloud mergeClouds(const std::vector<SceneCloud>& clouds) {
  SceneCloud out;
  const auto first = std::find_if(clouds.begin(), clouds.end(), [](const SceneCloud& c) { return !c.empty(); });
  const bool has_color = first != clouds.end() && !first->colors.empty();
  for (const SceneCloud& c : clouds) {
    VKL_CHECK(c.empty() || (!c.colors.empty()) == has_color) << "mergeClouds: some clouds have colours and some not";
    out.positions.insert(out.positions.end(), c.positions.begin(), c.positions.end());
    out.normals.insert(out.normals.end(), c.normals.begin(), c.normals.end());
    out.colors.insert(out.colors.end(), c.colors.begin(), c.colors.end());
    out.viewpoints.insert(out.viewpoints.end(), c.viewpoints.begin(), c.viewpoints.end());
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

AlignTarget makeTarget(const SceneCloud& cloud, const std::optional<Eigen::Isometry3d>& T_world_table,
                       double table_clearance_m) {
  AlignTarget t;
  t.viewpoints = cloud.viewpoints;
  t.T_world_table = T_world_table;
  t.all_points = cloud.positions;
  if (!T_world_table) {
    t.points = cloud.positions;
    t.colors = cloud.colors;
    return t;
  }
  const std::vector<uint32_t> keep = aboveTable(cloud.positions, *T_world_table, table_clearance_m, 1e9);
  t.points.reserve(keep.size());
  for (uint32_t i : keep) {
    t.points.push_back(cloud.positions[i]);
    if (!cloud.colors.empty()) t.colors.push_back(cloud.colors[i]);
  }
  return t;
}

Eigen::Isometry3d poseOfFrame(const Trajectory& traj, const io::FrameSource& log, size_t i, const std::string& what) {
  if (traj.size() == log.size()) return traj.poses[i].T_world_camera;
  const double t = log.timestamp(i);
  const auto it = std::lower_bound(traj.poses.begin(), traj.poses.end(), t,
                                   [](const StampedPose& p, double x) { return p.timestamp < x; });
  const StampedPose* best = nullptr;
  if (it != traj.poses.end()) best = &*it;
  if (it != traj.poses.begin() && (!best || t - std::prev(it)->timestamp < best->timestamp - t)) best = &*std::prev(it);
  VKL_CHECK(best && std::abs(best->timestamp - t) <= 0.02)
      << what << ": no pose for frame " << i << " (t = " << t << " s) within 20 ms";
  return best->T_world_camera;
}

namespace {

std::vector<Eigen::Vector3d> cameraCentres(const Trajectory& traj, size_t max_count) {
  std::vector<Eigen::Vector3d> c;
  const size_t n = traj.size(), step = std::max<size_t>(1, (n + max_count - 1) / max_count);
  for (size_t i = 0; i < n; i += step) c.push_back(traj.poses[i].T_world_camera.translation());
  return c;
}

}  // namespace

std::vector<Eigen::Isometry3d> sceneCameraPoses(const scene::Scene& scene, size_t max_count) {
  const std::string traj_path = scene.path(scene.files.trajectory);
  if (traj_path.empty() || !fs::exists(traj_path)) return {Eigen::Isometry3d::Identity()};
  const Trajectory traj = io::readTrajectory(traj_path);
  VKL_CHECK(!traj.empty()) << traj_path << ": no poses";
  std::vector<Eigen::Isometry3d> poses;
  const size_t n = traj.size(), step = std::max<size_t>(1, (n + max_count - 1) / max_count);
  for (size_t i = 0; i < n; i += step) poses.push_back(traj.poses[i].T_world_camera);
  return poses;
}

SceneCloud loadSceneCloud(const scene::Scene& scene, const SceneCloudOptions& o, std::string* source) {
  const std::string traj_path = scene.path(scene.files.trajectory);
  const bool has_traj = !traj_path.empty() && fs::exists(traj_path);
  const std::string map = scene.path(kMapFile);
  const std::string mesh = scene.files.mesh.empty() ? "" : scene.path(scene.files.mesh);
  VKL_CHECK(o.cloud_path != "mesh" || !mesh.empty())
      << scene.folder << "/scene.yaml: no 'mesh' for --cloud mesh; make one with 'vklabel mesh " << scene.folder << "'";
  if (!o.cloud_path.empty() || (!o.frame && (fs::exists(map) || !mesh.empty()))) {
    const std::string path = o.cloud_path == "mesh" || (o.cloud_path.empty() && !fs::exists(map)) ? mesh
                             : o.cloud_path.empty()                                              ? map
                                                                                                 : o.cloud_path;
    SceneCloud cloud = loadPlyCloud(path, o.min_confidence, o.voxel_m);
    VKL_CHECK(!cloud.empty()) << path << ": no points" << (o.min_confidence ? " above the confidence threshold" : "");
    if (has_traj) cloud.viewpoints = cameraCentres(io::readTrajectory(traj_path), 64);
    if (source) *source = path + " (" + std::to_string(cloud.size()) + " points)";
    return cloud;
  }
  io::LogOptions log_options;
  log_options.camera_file = scene.path(scene.files.camera);
  const auto log = io::openLog(scene.path(scene.files.log), log_options);
  VKL_CHECK(log->size() > 0) << scene.path(scene.files.log) << ": log has no frames";
  std::optional<Trajectory> traj;
  if (has_traj) traj = io::readTrajectory(traj_path);
  std::vector<size_t> frames;
  if (o.frame) {
    VKL_CHECK(*o.frame >= 0 && size_t(*o.frame) < log->size())
        << scene.folder << ": frame " << *o.frame << " outside the log's 0.." << log->size() - 1;
    VKL_CHECK(traj || *o.frame == 0) << scene.folder << ": no " << scene.files.trajectory
                                     << ", so only frame 0 (the world frame) can be back-projected";
    frames.push_back(size_t(*o.frame));
  } else {
    VKL_CHECK(traj) << scene.folder << ": no " << kMapFile << " and no " << scene.files.trajectory
                    << ": run 'vklabel fuse' first, or use one frame (--frame 0)";
    const size_t n = std::min(log->size(), size_t(std::max(1, o.frames)));
    for (size_t k = 0; k < n; ++k) frames.push_back(n == 1 ? 0 : k * (log->size() - 1) / (n - 1));
  }
  std::vector<SceneCloud> views;
  for (size_t i : frames) {
    const Frame f = log->read(i);
    const Eigen::Isometry3d T = traj ? poseOfFrame(*traj, *log, i, traj_path) : Eigen::Isometry3d::Identity();
    views.push_back(cloudFromDepth(f, T, o.depth));
  }
  SceneCloud cloud = frames.size() == 1 ? std::move(views.front()) : voxelDownsample(mergeClouds(views), o.voxel_m);
  VKL_CHECK(!cloud.empty()) << scene.path(scene.files.log) << ": no valid depth in the frames used";
  if (source)
    *source = std::to_string(frames.size()) + " frame(s) of " + scene.path(scene.files.log) + " (" +
              std::to_string(cloud.size()) + " points)";
  return cloud;
}

}  // namespace vklabel::align
