#pragma once
// Dataset exporters: one class per format behind one small interface. The label job
// (core/render/label_job.h) renders every frame once and hands the result to each chosen exporter.
// Each format writes its own folder under the labels folder (docs/export.md):
//   labelfusion/  LabelFusion's images/ layout, posegraph.posegraph, registration_result.yaml
//   bop/          BOP scenewise: models/ in mm and train/000000/ (scene_*.json, rgb, depth, masks)
//   coco/         COCO instance segmentation (uncompressed RLE of the visible masks)
// Metres inside; millimetres and integer depth units appear only in the files.
#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/export/export_times.h"
#include "core/util/thread_pool.h"
#include "core/types/frame.h"
#include "core/types/intrinsics.h"
#include "core/types/labels.h"
#include "core/types/mesh.h"
#include "core/types/object.h"
#include "core/types/trajectory.h"

namespace vklabel::exporters {

enum class Format { LabelFusion, Bop, Coco };
const char* formatName(Format f);  // "labelfusion", "bop", "coco" (also the folder names)
// "labelfusion,bop,coco" in any order; unknown or repeated names throw vklabel::Error.
std::vector<Format> parseFormats(const std::string& list);
std::vector<Format> allFormats();

// Shortest decimal text that reads back as the same double (locale-independent): how the formats
// write numbers.
std::string num(double v);

// One object class: BOP obj_id and COCO category (id = class id = library label).
struct ExportClass {
  int id = 0;
  std::string name;        // library key
  std::string class_name;  // human-readable (library class_name, else name)
  std::string mesh_path;
  std::shared_ptr<const Mesh> mesh;  // loaded for classes placed in the scene, else null
  ObjectSymmetries symmetries;       // the library's, in the mesh frame (mesh::objectSymmetries)
};

struct ExportScene {
  std::string out_dir;  // labels folder; each format writes out_dir/<formatName>
  Intrinsics intrinsics;
  std::vector<ObjectInstance> objects;  // in render order
  std::vector<ExportClass> classes;  // sorted by id
  // T_world_camera of every log frame that has a pose (all of them, or the range fused), in log
  // order, stamped with the log's timestamps.
  Trajectory trajectory;
  std::vector<Format> formats;  // the formats to write (COCO points at another's images)
  // Digest of everything the labels depend on. A format folder holding frames made from other
  // inputs is emptied before writing, so old and new frames never mix in a per-scene file.
  std::string fingerprint;
  ExportTimes* times = nullptr;  // collects the exporters' CPU time by stage when set
};

// One rendered frame. Shared pointers so exporters' jobs can keep the data alive cheaply.
// A frame's colour image as PNG bytes, encoded on first use and shared by every format that
// writes it (LabelFusion's _rgb.png and BOP's rgb/ are the same file). Thread-safe.
class ColorPng {
 public:
  explicit ColorPng(std::shared_ptr<const Frame> frame) : frame_(std::move(frame)) {}
  const std::vector<uint8_t>& bytes() const;

 private:
  std::shared_ptr<const Frame> frame_;
  mutable std::once_flag once_;
  mutable std::vector<uint8_t> bytes_;
};

// A 0/1 mask, one bit per pixel as the label rasteriser packs it: pixel (u, v) is bit u % 32 of
// word v * words_per_row + u / 32. The exporters encode mask PNGs, boxes and COCO RLE straight
// from the bits, with no image per mask.
struct BitMask {
  int width = 0, height = 0;
  uint32_t words_per_row = 0;
  const uint32_t* words = nullptr;
  bool at(int u, int v) const { return words[size_t(v) * words_per_row + size_t(u) / 32] >> (u % 32) & 1u; }
  const uint32_t* row(int v) const { return words + size_t(v) * words_per_row; }
};

// A frame's per-object masks (copied out of the renderer's readback memory): per object the
// amodal mask then the visible mask, in LabelFrame::objects order.
struct FrameMasks {
  int width = 0, height = 0;
  uint32_t words_per_row = 0;
  std::vector<uint32_t> words;  // [object][amodal, visible][row][word]
  BitMask amodal(size_t object) const { return plane(2 * object); }
  BitMask visible(size_t object) const { return plane(2 * object + 1); }

 private:
  BitMask plane(size_t p) const {
    return {width, height, words_per_row, words.data() + p * size_t(words_per_row) * size_t(height)};
  }
};

struct ExportFrame {
  int index = 0;  // 0-based log frame: BOP im_id, COCO image id; LabelFusion numbers from 1
  double timestamp = 0.0;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::shared_ptr<const Frame> frame;  // colour (RGB) and sensor depth (metres)
  // Labels and per-object statistics; the objects' mask images are left empty: the masks are in
  // `masks` (set when an exporter needsMasks()).
  std::shared_ptr<const LabelFrame> labels;
  std::shared_ptr<const FrameMasks> masks;
  std::shared_ptr<const ColorPng> color_png;  // of `frame`, shared by the formats; may be null
};

class Exporter {
 public:
  virtual ~Exporter() = default;
  virtual Format format() const = 0;
  // Whether writeFrame needs the per-object masks (LabelRenderer's with_masks).
  virtual bool needsMasks() const = 0;
  // Creates the folder and writes the files that do not depend on frames (models, pose graph).
  virtual void begin() = 0;
  // Every file that frame `index` produces. Writes are atomic, so a frame whose files all exist
  // is complete: a resumed run renders exactly the frames with a file missing.
  virtual std::vector<std::string> frameFiles(int index) const = 0;
  // The colour image this format writes for frame `index`; empty when it writes none.
  virtual std::string colorImagePath(int index) const = 0;
  // Queues the frame's encodes and writes, including its per-frame record (a small JSON in the
  // format's hidden .frames/ folder from which finish() builds the per-scene files).
  virtual void writeFrame(const ExportFrame& frame, util::ThreadPool& jobs) = 0;
  // Writes the per-scene files from every per-frame record on disk; call after jobs.wait().
  virtual void finish() = 0;
};

// The exporters of scene.formats (COCO last). Checks the scene against each format's limits
// (e.g. LabelFusion's 8-bit labels) and throws vklabel::Error naming the offending object;
// writes nothing. COCO refers to the colour images of BOP, else LabelFusion, else writes its own.
std::vector<std::unique_ptr<Exporter>> makeExporters(const ExportScene& scene);

// COCO's uncompressed RLE of a 0/1 mask, exactly as bop_toolkit's
// pycoco_utils.binary_mask_to_rle: pixels in column-major (Fortran) order, alternating run
// lengths starting with a run of zeros (0 when the first pixel is set).
std::vector<uint32_t> cocoRle(const BitMask& mask);

}  // namespace vklabel::exporters
