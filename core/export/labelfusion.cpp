// LabelFusion's per-log layout (RobotLocomotion/LabelFusion, docs/data_organization.rst and
// modules/labelfusion/rendertrainingimages.py), so its training scripts read our output:
//   images/NNNNNNNNNN_{rgb,depth,labels,color_labels}.png, _poses.yaml, _utime.txt
//     (numbered from 1 as LabelFusion does: log frame i is image i + 1)
//   posegraph.posegraph       "t x y z qx qy qz qw" per log frame: camera -> first camera
//   registration_result.yaml  object -> first camera, [[x, y, z], [w, x, y, z]]
// LabelFusion's world is the first camera of the log, so both files are relative to it
// (T_cam0_x = T_world_camera(0)^-1 * T_world_x), whatever our scene's world frame is.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "core/export/label_colors.h"
#include "core/export/output.h"
#include "core/io/image_io.h"
#include "core/types/error.h"

namespace vklabel::exporters::detail {

namespace {

namespace fs = std::filesystem;

// "[[x, y, z], [w, x, y, z]]": LabelFusion's pose (director's transformUtils.poseFromTransform),
// quaternion order w x y z.
std::string poseText(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d t = T.translation();
  const Eigen::Quaterniond q = canonicalQuaternion(T.rotation());
  return "[[" + num(t.x()) + ", " + num(t.y()) + ", " + num(t.z()) + "], [" + num(q.w()) + ", " + num(q.x()) + ", " +
         num(q.y()) + ", " + num(q.z()) + "]]";
}

class LabelFusionExporter : public Exporter {
 public:
  explicit LabelFusionExporter(const ExportScene& s) : scene_(s), dir_((fs::path(s.out_dir) / "labelfusion").string()) {
    for (const auto& o : s.objects)
      VKL_CHECK(o.class_id >= 1 && o.class_id <= 255)
          << "labelfusion: object '" << o.object << "' (instance " << o.instance_id << ") has class id " << o.class_id
          << ", but LabelFusion's _labels.png is 8-bit (class ids 1..255); renumber the object library or choose "
             "--format bop,coco";
    VKL_CHECK(!s.trajectory.empty()) << "labelfusion: no camera poses";
    // _poses.yaml and registration_result.yaml are keyed by object name; an object placed twice
    // gets "<name>_<instance id>" for each of its instances.
    std::map<std::string, int> uses;
    for (const auto& o : s.objects) ++uses[o.object];
    for (const auto& o : s.objects)
      keys_.push_back(uses[o.object] > 1 ? o.object + "_" + std::to_string(o.instance_id) : o.object);
    T_cam0_world_ = s.trajectory.poses.front().T_world_camera.inverse();
  }

  Format format() const override { return Format::LabelFusion; }
  bool needsMasks() const override { return false; }

  void begin() override {
    prepareFormatDir(dir_, scene_.fingerprint);
    fs::create_directories(fs::path(dir_) / "images");
    std::string graph;
    for (const auto& p : scene_.trajectory.poses) {
      const Eigen::Isometry3d T = T_cam0_world_ * p.T_world_camera;
      const Eigen::Quaterniond q = canonicalQuaternion(T.rotation());
      graph += stampText(p.timestamp);
      // Quaternion order x y z w (LabelFusion's reader: "quat data from file is ordered as x, y, z, w").
      for (double v : {T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w()})
        graph.append(" ").append(num(v));
      graph += "\n";
    }
    writeText((fs::path(dir_) / "posegraph.posegraph").string(), graph);
    std::string reg =
        "# vklabel render: object poses in the first camera frame (LabelFusion's world),\n"
        "# pose: [[x, y, z], [w, x, y, z]] (object -> first camera, metres, quaternion w x y z)\n";
    for (size_t k = 0; k < scene_.objects.size(); ++k) {
      const auto& o = scene_.objects[k];
      reg += keys_[k] + ":\n  filename: " + Json(o.mesh_path).dump() +
             "\n  pose: " + poseText(T_cam0_world_ * o.T_world_object) + "\n";
    }
    writeText((fs::path(dir_) / "registration_result.yaml").string(), reg);
  }

  std::vector<std::string> frameFiles(int index) const override {
    const std::string b = base(index);
    return {b + "_rgb.png", b + "_depth.png", b + "_labels.png", b + "_color_labels.png", b + "_poses.yaml",
            b + "_utime.txt"};
  }

  std::string colorImagePath(int index) const override { return base(index) + "_rgb.png"; }

  void writeFrame(const ExportFrame& f, util::ThreadPool& jobs) override {
    jobs.submit([this, f] {
      const StageTimer timer(scene_.times, ExportTimes::kRecords);  // the stages below time themselves
      const std::string b = base(f.index);
      const LabelFrame& L = *f.labels;
      writeColorPng(b + "_rgb.png", f);
      writeDepthPng(b + "_depth.png", *f.frame, 1000.0);  // uint16 millimetres
      std::vector<uint8_t> labels, color_labels;
      {
        const StageTimer png(nullptr, ExportTimes::kLabelPng);
        const ImageU16& ids = L.class_ids;
        // Class ids <= 255: checked in the constructor.
        io::encodePngGray8(ids.width, ids.height, io::PngContent::Runs, [&](int y, uint8_t* row) {
          const uint16_t* src = ids.row(y);
          for (int x = 0; x < ids.width; ++x) row[x] = uint8_t(src[x]);
        }, labels);
        color_labels = io::encodePngRgb8(colorLabels(L.class_ids, &f.frame->color));
      }
      writeBytes(b + "_labels.png", labels);
      writeBytes(b + "_color_labels.png", color_labels);
      writeText(b + "_poses.yaml", posesYaml(L));
      writeText(b + "_utime.txt", std::to_string(utime(f.timestamp)) + "\n");
    });
  }

  void finish() override {}  // nothing per scene depends on the frames

 private:
  std::string base(int index) const { return (fs::path(dir_) / "images" / padded(index + 1, 10)).string(); }

  // Timestamps as ElasticFusion writes them, seconds with 6 decimals.
  static std::string stampText(double t) {
    char buf[48];
    std::snprintf(buf, sizeof(buf), "%.6f", t);
    return buf;
  }
  // LabelFusion finds a frame's camera pose by searchsorted(int(t_posegraph * 1e6), utime). The
  // utime we write is exactly that integer (same parse, multiply and truncation in doubles), so the
  // lookup hits the frame's own pose instead of a neighbour when t * 1e6 rounds below an integer.
  static long long utime(double t) { return (long long)(std::strtod(stampText(t).c_str(), nullptr) * 1e6); }

  // Per object visible in the label image: label, num_pixels (its label pixels), pose T_camera_object.
  std::string posesYaml(const LabelFrame& L) const {
    std::map<uint16_t, size_t> pixels;  // by instance id
    for (uint16_t id : L.instance_ids.data)
      if (id) ++pixels[id];
    std::vector<size_t> order;
    for (size_t k = 0; k < L.objects.size(); ++k)
      if (pixels.count(L.objects[k].instance_id)) order.push_back(k);
    // LabelFusion lists objects by label.
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return L.objects[a].class_id < L.objects[b].class_id; });
    std::string y;
    for (size_t k : order) {
      const ObjectLabel& o = L.objects[k];
      y += keys_[k] + ":\n  label: " + std::to_string(o.class_id) + "\n  num_pixels: " +
           std::to_string(pixels[o.instance_id]) + "\n  pose: " + poseText(o.T_camera_object) + "\n";
    }
    return y.empty() ? "{}\n" : y;
  }

  ExportScene scene_;
  std::string dir_;
  std::vector<std::string> keys_;  // per object
  Eigen::Isometry3d T_cam0_world_;
};

}  // namespace

std::unique_ptr<Exporter> makeLabelFusion(const ExportScene& scene) {
  return std::make_unique<LabelFusionExporter>(scene);
}

}  // namespace vklabel::exporters::detail
