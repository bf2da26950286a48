#pragma once
// Private helpers shared by the exporters: one JSON writer, one text writer, the per-frame
// records, the format folder's input fingerprint, and the pose conversions at the file boundary.
#include <Eigen/Geometry>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/export/exporter.h"
#include "core/types/image.h"

namespace vklabel::exporters::detail {

using Json = nlohmann::ordered_json;  // keeps insertion order: files are reproducible byte for byte

// Atomic. Containers down to `expand` levels get one item per line, deeper ones stay on one
// line: the layout of bop_toolkit's save_json, readable and still small.
void writeJson(const std::string& path, const Json& value, int expand = 2);
Json readJson(const std::string& path);
void writeText(const std::string& path, const std::string& text);  // atomic
void writeBytes(const std::string& path, const std::vector<uint8_t>& bytes);  // atomic; timed as kWrites

// The format folder's per-frame records: DIR/.frames/NNNNNN.json.
class FrameRecords {
 public:
  explicit FrameRecords(const std::string& format_dir);
  std::string path(int index) const;
  void write(int index, const Json& record) const;
  std::vector<std::pair<int, Json>> readAll() const;  // sorted by frame index

 private:
  std::string dir_;
};

// Creates `dir`; when it holds output made from other inputs (DIR/.frames/inputs differs from
// `fingerprint`) it is emptied first, else only a killed run's temporary files are removed.
// Records the fingerprint.
void prepareFormatDir(const std::string& dir, const std::string& fingerprint);

// Quaternion of R with w >= 0: q and -q are the same rotation, one sign keeps files reproducible.
Eigen::Quaterniond canonicalQuaternion(const Eigen::Matrix3d& R);
// Row-major 3x3 as 9 numbers (BOP's cam_R_*), translation in millimetres (BOP's cam_t_*).
Json rowMajor(const Eigen::Matrix3d& R);
Json millimetres(const Eigen::Vector3d& t_m);

// The frame's sensor depth as a 16-bit PNG of integer units at `path` (atomic): the log's own
// file when it is a PNG in these units (Frame::depth_stored), else converted row by row into
// the encoder: value = round(d * units_per_metre); 0 stays 0 and a depth beyond 65534 units
// becomes 0 ("no measurement") rather than a wrong clamped value.
void writeDepthPng(const std::string& path, const Frame& frame, double units_per_metre);
// The frame's colour image as a PNG at `path` (atomic): its shared encoding (ExportFrame::color_png)
// when there is one, else encoded here.
void writeColorPng(const std::string& path, const ExportFrame& f);
// A mask as the 0/255 PNG image BOP stores (atomic), straight from its bits.
void writeMaskPng(const std::string& path, const BitMask& mask);
// "%06d"-style zero padding.
std::string padded(int value, int digits);

// The formats (one file each).
std::unique_ptr<Exporter> makeLabelFusion(const ExportScene& scene);
std::unique_ptr<Exporter> makeBop(const ExportScene& scene);
// `images`: the exporter whose colour images the annotations name; null = COCO writes its own.
std::unique_ptr<Exporter> makeCoco(const ExportScene& scene, const Exporter* images);

}  // namespace vklabel::exporters::detail
