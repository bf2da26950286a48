#include "core/align/cloud.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string_view>

#include "core/align/table.h"
#include "core/io/frame_source.h"
#include "core/io/files.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "core/types/error.h"

namespace vklabel::align {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// PLY point clouds. The mesh loader (core/mesh) needs triangles and drops per-vertex extras such as
// confidence, so point clouds get this small reader of the vertex element.

namespace {

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };

bool plyType(std::string_view name, PlyType& t) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::I8},   {"int8", PlyType::I8},     {"uchar", PlyType::U8},   {"uint8", PlyType::U8},
      {"short", PlyType::I16}, {"int16", PlyType::I16},   {"ushort", PlyType::U16}, {"uint16", PlyType::U16},
      {"int", PlyType::I32},   {"int32", PlyType::I32},   {"uint", PlyType::U32},   {"uint32", PlyType::U32},
      {"float", PlyType::F32}, {"float32", PlyType::F32}, {"double", PlyType::F64}, {"float64", PlyType::F64}};
  for (const auto& [n, type] : kNames)
    if (n == name) return t = type, true;
  return false;
}

size_t plySize(PlyType t) {
  switch (t) {
    case PlyType::I8:
    case PlyType::U8:
      return 1;
    case PlyType::I16:
    case PlyType::U16:
      return 2;
    case PlyType::I32:
    case PlyType::U32:
    case PlyType::F32:
      return 4;
    case PlyType::F64:
      return 8;
  }
  return 0;
}

// Full-scale value of an integer colour type (floats are already in [0, 1]).
double colorScale(PlyType t) {
  switch (t) {
    case PlyType::U8:
      return 255.0;
    case PlyType::U16:
      return 65535.0;
    default:
      return 1.0;
  }
}

template <typename T>
double loadAs(const unsigned char* p, bool swap) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return double(v);
}

double decode(PlyType t, const unsigned char* p, bool swap) {
  switch (t) {
    case PlyType::I8:
      return loadAs<int8_t>(p, swap);
    case PlyType::U8:
      return loadAs<uint8_t>(p, swap);
    case PlyType::I16:
      return loadAs<int16_t>(p, swap);
    case PlyType::U16:
      return loadAs<uint16_t>(p, swap);
    case PlyType::I32:
      return loadAs<int32_t>(p, swap);
    case PlyType::U32:
      return loadAs<uint32_t>(p, swap);
    case PlyType::F32:
      return loadAs<float>(p, swap);
    case PlyType::F64:
      return loadAs<double>(p, swap);
  }
  return 0.0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::F32;
  bool list = false;
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> props;
};

std::vector<std::string_view> splitWords(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

}  // namespace

SceneCloud loadPlyCloud(const std::string& path, std::optional<double> min_confidence) {
  const std::vector<uint8_t> bytes = io::readFileBytes(path);
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  VKL_CHECK(text.starts_with("ply")) << path << ": not a PLY file (no 'ply' magic)";

  // Header.
  enum class Format { Ascii, Little, Big } format = Format::Ascii;
  bool have_format = false;
  std::vector<PlyElement> elements;
  size_t pos = 0, body = std::string_view::npos;
  int line_no = 0;
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    VKL_CHECK(nl != std::string_view::npos) << path << ": header has no end_header line";
    const std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    const auto w = splitWords(line);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info" || w[0] == "ply") continue;
    if (w[0] == "end_header") {
      body = pos;
      break;
    }
    if (w[0] == "format") {
      VKL_CHECK(w.size() >= 2) << path << ":" << line_no << ": format line needs a format name";
      if (w[1] == "ascii")
        format = Format::Ascii;
      else if (w[1] == "binary_little_endian")
        format = Format::Little;
      else if (w[1] == "binary_big_endian")
        format = Format::Big;
      else
        VKL_FAIL() << path << ":" << line_no << ": unknown PLY format '" << w[1] << "'";
      have_format = true;
    } else if (w[0] == "element") {
      VKL_CHECK(w.size() == 3) << path << ":" << line_no << ": element line needs a name and a count";
      PlyElement e;
      e.name = std::string(w[1]);
      const auto r = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      VKL_CHECK(r.ec == std::errc() && r.ptr == w[2].data() + w[2].size())
          << path << ":" << line_no << ": bad element count '" << w[2] << "'";
      elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      VKL_CHECK(!elements.empty()) << path << ":" << line_no << ": property before any element";
      PlyProperty p;
      if (w.size() == 5 && w[1] == "list") {
        p.list = true;
        VKL_CHECK(plyType(w[2], p.type) && plyType(w[3], p.type)) << path << ":" << line_no << ": unknown list types";
        p.name = std::string(w[4]);
      } else {
        VKL_CHECK(w.size() == 3 && plyType(w[1], p.type))
            << path << ":" << line_no << ": bad property line '" << line << "'";
        p.name = std::string(w[2]);
      }
      elements.back().props.push_back(p);
    } else {
      VKL_FAIL() << path << ":" << line_no << ": unexpected header line '" << line << "'";
    }
  }
  VKL_CHECK(body != std::string_view::npos) << path << ": header has no end_header line";
  VKL_CHECK(have_format) << path << ": header has no format line";

  // Only the vertex element is read; elements before it are skipped (they must have fixed size
  // in binary files), elements after it are ignored.
  size_t skip_rows = 0, skip_bytes = 0;
  const PlyElement* vertex = nullptr;
  for (const PlyElement& e : elements) {
    if (e.name == "vertex") {
      vertex = &e;
      break;
    }
    skip_rows += e.count;
    for (const PlyProperty& p : e.props) {
      VKL_CHECK(!p.list || format == Format::Ascii)
          << path << ": element '" << e.name << "' before the vertices has a list property; cannot skip it";
      skip_bytes += e.count * plySize(p.type);
    }
  }
  VKL_CHECK(vertex) << path << ": no 'vertex' element";
  constexpr int kSlots = 11;
  int slot[kSlots];  // x y z nx ny nz red green blue confidence radius (index into props, or -1)
  static constexpr const char* kSlotNames[kSlots] = {"x",   "y",     "z",    "nx",         "ny",    "nz",
                                                     "red", "green", "blue", "confidence", "radius"};
  for (int s = 0; s < kSlots; ++s) {
    slot[s] = -1;
    for (size_t k = 0; k < vertex->props.size(); ++k)
      if (vertex->props[k].name == kSlotNames[s]) {
        VKL_CHECK(!vertex->props[k].list) << path << ": vertex property '" << kSlotNames[s] << "' is a list";
        slot[s] = int(k);
      }
  }
  for (int s = 0; s < 6; ++s)
    VKL_CHECK(slot[s] >= 0) << path << ": vertex has no '" << kSlotNames[s]
                            << "' property (a scene cloud needs x y z nx ny nz)";
  const bool has_color = slot[6] >= 0 && slot[7] >= 0 && slot[8] >= 0;
  const bool has_confidence = slot[9] >= 0, has_radius = slot[10] >= 0;
  VKL_CHECK(!min_confidence || has_confidence)
      << path << ": a confidence threshold was given but the vertices have no 'confidence' property";
  for (const PlyProperty& p : vertex->props)
    VKL_CHECK(!p.list || format == Format::Ascii)
        << path << ": vertex list property '" << p.name << "' is not supported";

  SceneCloud cloud;
  cloud.positions.reserve(vertex->count);
  cloud.normals.reserve(vertex->count);
  if (has_color) cloud.colors.reserve(vertex->count);
  if (has_confidence) cloud.confidences.reserve(vertex->count);
  if (has_radius) cloud.radii.reserve(vertex->count);
  std::vector<double> v(vertex->props.size());
  const auto keep = [&](size_t row) {
    for (int s = 0; s < 6; ++s)
      VKL_CHECK(std::isfinite(v[size_t(slot[s])])) << path << ": vertex " << row << ": non-finite " << kSlotNames[s];
    if (min_confidence && v[size_t(slot[9])] < *min_confidence) return;
    Eigen::Vector3f n(float(v[size_t(slot[3])]), float(v[size_t(slot[4])]), float(v[size_t(slot[5])]));
    const float len = n.norm();
    if (!(len > 1e-6f)) return;  // surfels without a normal carry no surface
    cloud.positions.emplace_back(float(v[size_t(slot[0])]), float(v[size_t(slot[1])]), float(v[size_t(slot[2])]));
    cloud.normals.push_back(n / len);
    if (has_color) {
      Eigen::Vector3f c;
      for (int k = 0; k < 3; ++k)
        c[k] = float(v[size_t(slot[6 + k])] / colorScale(vertex->props[size_t(slot[6 + k])].type));
      cloud.colors.push_back(c.cwiseMax(0.0f).cwiseMin(1.0f));
    }
    if (has_confidence) cloud.confidences.push_back(float(v[size_t(slot[9])]));
    if (has_radius) {
      const double r = v[size_t(slot[10])];
      VKL_CHECK(std::isfinite(r) && r >= 0.0) << path << ": vertex " << row << ": radius " << r << " is not a length";
      cloud.radii.push_back(float(r));
    }
  };

  if (format == Format::Ascii) {
    std::string_view rest = text.substr(body);
    int line = line_no;
    auto nextLine = [&]() -> std::string_view {
      VKL_CHECK(!rest.empty()) << path << ": file ends early (line " << line << ")";
      const size_t nl = rest.find('\n');
      const std::string_view l = rest.substr(0, nl);
      rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
      ++line;
      return l;
    };
    for (size_t i = 0; i < skip_rows; ++i) nextLine();
    for (size_t row = 0; row < vertex->count; ++row) {
      const auto w = splitWords(nextLine());
      VKL_CHECK(w.size() >= v.size()) << path << ":" << line << ": vertex " << row << " has " << w.size()
                                      << " values, expected " << v.size();
      for (size_t k = 0; k < v.size(); ++k) {
        std::string_view tok = w[k];
        if (tok.starts_with('+')) tok.remove_prefix(1);
        const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v[k]);
        VKL_CHECK(r.ec == std::errc() && r.ptr == tok.data() + tok.size())
            << path << ":" << line << ": bad number '" << w[k] << "'";
      }
      keep(row);
    }
  } else {
    const bool swap = (format == Format::Big) == (std::endian::native == std::endian::little);
    size_t stride = 0;
    std::vector<size_t> offset;
    for (const PlyProperty& p : vertex->props) offset.push_back(stride), stride += plySize(p.type);
    const size_t start = body + skip_bytes;
    VKL_CHECK(start + stride * vertex->count <= bytes.size())
        << path << ": file ends early (" << vertex->count << " vertices of " << stride << " bytes announced)";
    for (size_t row = 0; row < vertex->count; ++row) {
      const unsigned char* p = bytes.data() + start + row * stride;
      for (size_t k = 0; k < v.size(); ++k) v[k] = decode(vertex->props[k].type, p + offset[k], swap);
      keep(row);
    }
  }
  return cloud;
}

void writePlyCloud(const std::string& path, const SceneCloud& cloud, const std::vector<float>* confidence) {
  VKL_CHECK(!confidence || confidence->size() == cloud.size())
      << path << ": " << confidence->size() << " confidences for " << cloud.size() << " points";
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment vklabel scene cloud\nelement vertex " +
                       std::to_string(cloud.size()) +
                       "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
                       "property float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (confidence) header += "property float confidence\n";
  header += "end_header\n";
  std::vector<uint8_t> out(header.begin(), header.end());
  const size_t stride = 27 + (confidence ? 4 : 0);
  out.resize(header.size() + stride * cloud.size());
  static_assert(std::endian::native == std::endian::little, "writePlyCloud assumes a little-endian host");
  uint8_t* p = out.data() + header.size();
  for (size_t i = 0; i < cloud.size(); ++i, p += stride) {
    std::memcpy(p, cloud.positions[i].data(), 12);
    std::memcpy(p + 12, cloud.normals[i].data(), 12);
    const Eigen::Vector3f c = cloud.colors.empty() ? Eigen::Vector3f(0.5f, 0.5f, 0.5f) : cloud.colors[i];
    for (int k = 0; k < 3; ++k) p[24 + k] = uint8_t(std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255.0f));
    if (confidence) std::memcpy(p + 27, &(*confidence)[i], 4);
  }
  io::writeFileAtomic(path, out.data(), out.size());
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
  if (clouds.empty()) return out;
  const bool has_color = !clouds.front().colors.empty() || clouds.front().empty();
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

namespace {

// The trajectory pose of log frame i: by index when there is one pose per frame, else by the
// nearest timestamp (within 20 ms).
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

std::vector<Eigen::Vector3d> cameraCentres(const Trajectory& traj, size_t max_count) {
  std::vector<Eigen::Vector3d> c;
  const size_t n = traj.size(), step = std::max<size_t>(1, (n + max_count - 1) / max_count);
  for (size_t i = 0; i < n; i += step) c.push_back(traj.poses[i].T_world_camera.translation());
  return c;
}

}  // namespace

SceneCloud loadSceneCloud(const scene::Scene& scene, const SceneCloudOptions& o, std::string* source) {
  const std::string traj_path = scene.path(scene.files.trajectory);
  const bool has_traj = !traj_path.empty() && fs::exists(traj_path);
  const std::string map = scene.path(kMapFile);
  if (!o.cloud_path.empty() || (!o.frame && fs::exists(map))) {
    const std::string path = o.cloud_path.empty() ? map : o.cloud_path;
    SceneCloud cloud = loadPlyCloud(path, o.min_confidence);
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
