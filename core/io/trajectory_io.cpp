#include "core/io/trajectory_io.h"

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string_view>
#include <system_error>
#include <vector>

#include <Eigen/SVD>

#include "core/io/files.h"
#include "core/types/error.h"

namespace vklabel::io {

namespace fs = std::filesystem;

namespace {

// A quaternion may deviate this much from unit norm (files rounded to 4 decimals, like the TUM
// ground truth, reach ~1e-4); it is then normalised. Beyond that the line is rejected: a
// quaternion that far off means the columns are not x y z w, or the writer was broken.
constexpr double kQuaternionNormTolerance = 1e-3;
// Rotation blocks may deviate this much from orthonormal (max |R^T R - I|); 7-Scenes poses reach
// 2.4e-4. Accepted matrices are projected onto the nearest rotation so poses stay rigid.
constexpr double kOrthonormalTolerance = 1e-3;
constexpr double kBottomRowTolerance = 1e-6;

// Source position for error messages: "FILE:LINE".
struct Where {
  const std::string& path;
  int line;
};

std::ostream& operator<<(std::ostream& os, const Where& w) { return os << w.path << ":" << w.line; }

// Splits on blanks, tabs and commas (TUM's own scripts accept commas). A '#' ends the data.
std::vector<std::string_view> splitFields(std::string_view line) {
  if (size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
  std::vector<std::string_view> fields;
  size_t i = 0;
  auto sep = [](char c) { return c == ' ' || c == '\t' || c == ','; };
  while (i < line.size()) {
    while (i < line.size() && sep(line[i])) ++i;
    size_t j = i;
    while (j < line.size() && !sep(line[j])) ++j;
    if (j > i) fields.push_back(line.substr(i, j - i));
    i = j;
  }
  return fields;
}

// Reads a text file line by line, counting lines from 1.
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), in_(path) {
    VKL_CHECK(!fs::is_directory(path)) << path << ": is a folder, expected a trajectory file";
    VKL_CHECK(in_.is_open()) << path << ": cannot open (" << (fs::exists(path) ? std::strerror(errno) : "no such file")
                             << ")";
  }
  bool next(std::string& line) {
    if (!std::getline(in_, line)) {
      VKL_CHECK(!in_.bad()) << path_ << ":" << line_ + 1 << ": read error";
      return false;
    }
    ++line_;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // files written on Windows
    return true;
  }
  // The next line that holds data (not blank, not only a comment), and its fields.
  bool nextFields(std::string& line, std::vector<std::string_view>& fields) {
    while (next(line)) {
      fields = splitFields(line);
      if (!fields.empty()) return true;
    }
    return false;
  }
  Where where() const { return {path_, line_}; }

 private:
  const std::string& path_;
  std::ifstream in_;
  int line_ = 0;
};

double parseNumber(std::string_view tok, const Where& where, const char* what) {
  // from_chars rejects a leading '+'; accept it as strtod would.
  std::string_view digits = (tok.size() > 1 && tok[0] == '+') ? tok.substr(1) : tok;
  double v = 0.0;
  auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  VKL_CHECK(ec != std::errc::result_out_of_range) << where << ": " << what << " '" << tok
                                                  << "' is out of the range of a double";
  VKL_CHECK(ec == std::errc() && end == digits.data() + digits.size())
      << where << ": " << what << " '" << tok << "' is not a number";
  VKL_CHECK(std::isfinite(v)) << where << ": " << what << " is " << tok << " (NaN/Inf not allowed)";
  return v;
}

std::optional<long long> parseInteger(std::string_view tok) {
  long long v = 0;
  auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  if (ec != std::errc() || end != tok.data() + tok.size()) return std::nullopt;
  return v;
}

// Checks that M is a rigid transform (see the tolerances above) and returns it re-orthonormalised.
Eigen::Isometry3d rigidFromMatrix(const Eigen::Matrix4d& M, const Where& where) {
  VKL_CHECK(M.row(3).head<3>().cwiseAbs().maxCoeff() <= kBottomRowTolerance &&
            std::abs(M(3, 3) - 1.0) <= kBottomRowTolerance)
      << where << ": bottom row is " << M(3, 0) << " " << M(3, 1) << " " << M(3, 2) << " " << M(3, 3)
      << ", expected 0 0 0 1";
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  VKL_CHECK(ortho <= kOrthonormalTolerance)
      << where << ": rotation block is not orthonormal (max |R^T R - I| = " << ortho
      << ", tolerance " << kOrthonormalTolerance << "): not a rigid transform";
  VKL_CHECK(R.determinant() > 0.0)
      << where << ": rotation block has det " << R.determinant() << " (a reflection, not a rotation)";
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = svd.matrixU() * svd.matrixV().transpose();
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

// Parses one matrix row "a b c d" into M.row(r).
void parseMatrixRow(const std::string& line, const Where& where, int r, Eigen::Matrix4d& M) {
  auto f = splitFields(line);
  VKL_CHECK(f.size() == 4) << where << ": matrix row " << r + 1 << " has " << f.size()
                           << " values, expected 4";
  for (int c = 0; c < 4; ++c) M(r, c) = parseNumber(f[c], where, "matrix value");
}

// Shortest text that reads back as exactly the same double.
std::string formatNumber(double v, std::chars_format fmt = std::chars_format::general) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, fmt);
  VKL_CHECK(ec == std::errc()) << "cannot format number " << v;
  return std::string(buf, end);
}

std::string formatMatrix(const Eigen::Isometry3d& T) {
  const Eigen::Matrix4d M = T.matrix();
  std::string out;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      // Write the bottom row as exact integers: Isometry3d keeps it exact anyway.
      out += (r == 3) ? (c == 3 ? "1" : "0") : formatNumber(M(r, c));
      out += (c == 3) ? '\n' : ' ';
    }
  }
  return out;
}

void checkWritable(const std::string& path, const Trajectory& traj) {
  for (size_t k = 0; k < traj.size(); ++k) {
    const auto& p = traj.poses[k];
    VKL_CHECK(std::isfinite(p.timestamp) && p.T_world_camera.matrix().allFinite())
        << path << ": pose " << k << " has NaN/Inf values, refusing to write it";
  }
}

void checkFps(double fps, const std::string& path) {
  VKL_CHECK(std::isfinite(fps) && fps > 0.0) << path << ": frame rate must be > 0, got " << fps;
}

// "frame-NNNNNN.pose.txt" -> NNNNNN.
std::optional<long long> sevenScenesFrameNumber(const std::string& name) {
  constexpr std::string_view prefix = "frame-", suffix = ".pose.txt";
  if (name.size() <= prefix.size() + suffix.size() || !name.starts_with(prefix) || !name.ends_with(suffix))
    return std::nullopt;
  std::string_view digits(name);
  digits = digits.substr(prefix.size(), digits.size() - prefix.size() - suffix.size());
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) return std::nullopt;
  return parseInteger(digits);
}

std::string sevenScenesFileName(size_t k) {
  char name[48];
  std::snprintf(name, sizeof name, "frame-%06zu.pose.txt", k);
  return name;
}

}  // namespace

Trajectory readTumTrajectory(const std::string& path) {
  LineReader reader(path);
  Trajectory traj;
  std::string line;
  std::vector<std::string_view> f;
  while (reader.nextFields(line, f)) {
    const Where where = reader.where();
    VKL_CHECK(f.size() == 8) << where << ": " << f.size()
                             << " values, expected 8 (timestamp tx ty tz qx qy qz qw)";
    static constexpr const char* kNames[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = parseNumber(f[i], where, kNames[i]);
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // Eigen's constructor order is w x y z
    const double norm = q.norm();
    VKL_CHECK(std::abs(norm - 1.0) <= kQuaternionNormTolerance)
        << where << ": quaternion (qx qy qz qw) has norm " << norm << ", expected 1 (tolerance "
        << kQuaternionNormTolerance << ")";
    q.normalize();
    StampedPose p;
    p.timestamp = v[0];
    p.T_world_camera.linear() = q.toRotationMatrix();
    p.T_world_camera.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    traj.poses.push_back(p);
  }
  VKL_CHECK(!traj.empty()) << path << ": no poses (expected lines 'timestamp tx ty tz qx qy qz qw')";
  return traj;
}

void writeTumTrajectory(const std::string& path, const Trajectory& traj) {
  checkWritable(path, traj);
  std::string out = "# timestamp tx ty tz qx qy qz qw\n";
  for (const auto& p : traj.poses) {
    const Eigen::Quaterniond q(p.T_world_camera.rotation());
    const Eigen::Vector3d t = p.T_world_camera.translation();
    out += formatNumber(p.timestamp, std::chars_format::fixed);
    for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) out += ' ' + formatNumber(v);
    out += '\n';
  }
  writeFileAtomic(path, out.data(), out.size());
}

Trajectory readSevenScenesPoses(const std::string& folder, double fps) {
  checkFps(fps, folder);
  VKL_CHECK(fs::is_directory(folder)) << folder << ": " << (fs::exists(folder) ? "not a folder" : "no such folder");
  std::vector<std::pair<long long, std::string>> files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (auto n = sevenScenesFrameNumber(name)) files.emplace_back(*n, entry.path().string());
  }
  VKL_CHECK(!files.empty()) << folder << ": no frame-NNNNNN.pose.txt files";
  std::sort(files.begin(), files.end());
  for (size_t k = 1; k < files.size(); ++k)
    VKL_CHECK(files[k].first != files[k - 1].first)
        << folder << ": " << files[k - 1].second << " and " << files[k].second << " are the same frame";

  Trajectory traj;
  for (const auto& [frame, path] : files) {
    LineReader reader(path);
    Eigen::Matrix4d M;
    int rows = 0, first_line = 1;
    std::string line;
    std::vector<std::string_view> fields;
    while (reader.nextFields(line, fields)) {
      if (rows == 0) first_line = reader.where().line;
      VKL_CHECK(rows < 4) << reader.where() << ": extra line after the 4x4 matrix";
      parseMatrixRow(line, reader.where(), rows++, M);
    }
    VKL_CHECK(rows == 4) << reader.where() << ": file ends after " << rows << " matrix rows, expected 4";
    StampedPose p;
    p.timestamp = double(frame) / fps;
    p.T_world_camera = rigidFromMatrix(M, Where{path, first_line});
    traj.poses.push_back(p);
  }
  return traj;
}

void writeSevenScenesPoses(const std::string& folder, const Trajectory& traj) {
  checkWritable(folder, traj);
  std::error_code ec;
  fs::create_directories(folder, ec);
  VKL_CHECK(!ec) << folder << ": cannot create folder (" << ec.message() << ")";
  // Refuse to leave older pose files behind that a reader would mix with the new ones.
  for (const auto& entry : fs::directory_iterator(folder)) {
    auto n = sevenScenesFrameNumber(entry.path().filename().string());
    VKL_CHECK(!n || (*n >= 0 && size_t(*n) < traj.size()))
        << entry.path().string() << ": folder already holds pose files beyond the "
        << traj.size() << " being written";
  }
  for (size_t k = 0; k < traj.size(); ++k) {
    const std::string text = formatMatrix(traj.poses[k].T_world_camera);
    writeFileAtomic((fs::path(folder) / sevenScenesFileName(k)).string(), text.data(), text.size());
  }
}

Trajectory readRedwoodLog(const std::string& path, double fps) {
  checkFps(fps, path);
  LineReader reader(path);
  Trajectory traj;
  std::string line;
  std::vector<std::string_view> f;
  while (reader.nextFields(line, f)) {
    const int header_line = reader.where().line;
    const Where header{path, header_line};
    VKL_CHECK(f.size() == 3 && parseInteger(f[0]) && parseInteger(f[1]) && parseInteger(f[2]))
        << header << ": expected a pose header of 3 integers 'id id n', got '" << line << "'";
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      std::vector<std::string_view> row;
      VKL_CHECK(reader.nextFields(line, row))
          << reader.where() << ": file ends inside the matrix of the pose whose header is on line " << header_line;
      parseMatrixRow(line, reader.where(), r, M);
    }
    StampedPose p;
    p.timestamp = double(traj.size()) / fps;
    p.T_world_camera = rigidFromMatrix(M, header);
    traj.poses.push_back(p);
  }
  VKL_CHECK(!traj.empty()) << path << ": no poses (expected 'id id n' headers, each followed by a 4x4 matrix)";
  return traj;
}

void writeRedwoodLog(const std::string& path, const Trajectory& traj) {
  checkWritable(path, traj);
  std::string out;
  for (size_t k = 0; k < traj.size(); ++k) {
    // Open3D writes "i i i+1" (the ids of a fragment pair, then the count); readers ignore it.
    out += std::to_string(k) + ' ' + std::to_string(k) + ' ' + std::to_string(k + 1) + '\n';
    out += formatMatrix(traj.poses[k].T_world_camera);
  }
  writeFileAtomic(path, out.data(), out.size());
}

TrajectoryFormat detectTrajectoryFormat(const std::string& path) {
  if (fs::is_directory(path)) {
    for (const auto& entry : fs::directory_iterator(path))
      if (sevenScenesFrameNumber(entry.path().filename().string())) return TrajectoryFormat::SevenScenes;
    VKL_FAIL() << path << ": folder holds no frame-NNNNNN.pose.txt files";
  }
  LineReader reader(path);
  std::string line;
  std::vector<std::string_view> f;
  if (reader.nextFields(line, f)) {
    const bool redwood = f.size() == 3 && std::all_of(f.begin(), f.end(), [](std::string_view t) {
                           return parseInteger(t).has_value();
                         });
    return redwood ? TrajectoryFormat::RedwoodLog : TrajectoryFormat::Tum;
  }
  VKL_FAIL() << path << ": empty trajectory file";
}

Trajectory readTrajectory(const std::string& path, double fps) {
  switch (detectTrajectoryFormat(path)) {
    case TrajectoryFormat::SevenScenes: return readSevenScenesPoses(path, fps);
    case TrajectoryFormat::RedwoodLog: return readRedwoodLog(path, fps);
    case TrajectoryFormat::Tum: break;
  }
  return readTumTrajectory(path);
}

namespace {
std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}
}  // namespace

std::vector<int> posesOfFrames(const Trajectory& traj, const FrameSource& log, const std::string& path) {
  VKL_CHECK(!traj.empty()) << path << ": no poses (run vklabel fuse first)";
  std::vector<size_t> order(traj.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return traj.poses[a].timestamp < traj.poses[b].timestamp; });
  std::vector<int> pose(log.size(), -1);
  std::vector<bool> claimed(traj.size(), false);
  for (size_t i = 0; i < log.size(); ++i) {
    const double t = log.timestamp(i);
    auto it = std::lower_bound(order.begin(), order.end(), t,
                               [&](size_t k, double x) { return traj.poses[k].timestamp < x; });
    for (auto c : {it, it == order.begin() ? it : it - 1}) {
      if (c == order.end() || std::abs(traj.poses[*c].timestamp - t) > kMaxPoseTimeOffsetS) continue;
      if (pose[i] < 0 || std::abs(traj.poses[*c].timestamp - t) < std::abs(traj.poses[size_t(pose[i])].timestamp - t))
        pose[i] = int(*c);
    }
    if (pose[i] >= 0) claimed[size_t(pose[i])] = true;
  }
  for (size_t k = 0; k < traj.size(); ++k)
    VKL_CHECK(claimed[k]) << path << ": pose " << k + 1 << " (t = " << shortest(traj.poses[k].timestamp)
                          << " s) is not within " << kMaxPoseTimeOffsetS << " s of any frame of " << log.path()
                          << " (" << log.size() << " frames, t = " << shortest(log.timestamp(0)) << ".."
                          << shortest(log.timestamp(log.size() - 1)) << " s): is it this log's trajectory?";
  return pose;
}

}  // namespace vklabel::io
