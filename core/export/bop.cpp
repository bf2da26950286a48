// BOP scenewise format (bop_toolkit docs/bop_datasets_format.md):
//   bop/models/obj_OOOOOO.ply, models_info.json          meshes and sizes in millimetres
//   bop/train/000000/scene_camera.json, scene_gt.json, scene_gt_info.json
//   bop/train/000000/{rgb,depth}/IIIIII.png, {mask,mask_visib}/IIIIII_GGGGGG.png (0/255)
// im_id = log frame index, gt_id = the object's position in objects.yaml, obj_id = class id.
// Every placed object is listed in every image (as BOP datasets list a scene's objects);
// out-of-view ones have px_count_all 0 and empty masks. models_info.json carries the library's
// symmetries (symmetries_discrete / symmetries_continuous) for the evaluation of symmetric objects.
#include <filesystem>

#include "core/export/output.h"
#include "core/mesh/geometry.h"
#include "core/mesh/mesh_io.h"
#include "core/types/error.h"

namespace vklabel::exporters::detail {

namespace {

namespace fs = std::filesystem;

// Depth PNGs in 0.1 mm (as YCB-V in BOP): TUM's 0.2 mm steps survive, range up to 6.5534 m.
// depth_scale is what BOP multiplies the PNG by to get millimetres.
constexpr double kDepthUnitsPerMetre = 10000.0;
constexpr double kDepthScaleMm = 1000.0 / kDepthUnitsPerMetre;
// Split and scene id of the one scene we write. Labelled captures are training data.
constexpr const char* kSplit = "train";
constexpr int kSceneId = 0;

Json box(const std::array<int, 4>& b) { return Json::array({b[0], b[1], b[2], b[3]}); }

// models_info.json's symmetry keys as BOP datasets store them (read by bop_toolkit's
// misc.get_symmetry_transformations): discrete ones as 16 numbers of a row-major 4x4 with the
// translation in millimetres, continuous ones as {axis, offset (mm)}. Keys only when there are any.
void addSymmetries(Json& info, const ObjectSymmetries& symmetries) {
  if (!symmetries.discrete.empty()) {
    Json discrete = Json::array();
    for (const Eigen::Isometry3d& T : symmetries.discrete) {
      Eigen::Matrix4d M = T.matrix();
      M.topRightCorner<3, 1>() *= 1000.0;
      Json m = Json::array();
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m.push_back(M(r, c));
      discrete.push_back(m);
    }
    info["symmetries_discrete"] = discrete;
  }
  if (!symmetries.continuous.empty()) {
    Json continuous = Json::array();
    for (const ContinuousSymmetry& c : symmetries.continuous) {
      const Eigen::Vector3d axis = c.axis.normalized();
      continuous.push_back({{"axis", Json::array({axis.x(), axis.y(), axis.z()})}, {"offset", millimetres(c.offset)}});
    }
    info["symmetries_continuous"] = continuous;
  }
}

class BopExporter : public Exporter {
 public:
  explicit BopExporter(const ExportScene& s)
      : scene_(s),
        dir_((fs::path(s.out_dir) / "bop").string()),
        scene_dir_((fs::path(dir_) / kSplit / padded(kSceneId, 6)).string()),
        records_(dir_) {}

  Format format() const override { return Format::Bop; }
  bool needsMasks() const override { return true; }

  void begin() override {
    prepareFormatDir(dir_, scene_.fingerprint);
    for (const char* sub : {"rgb", "depth", "mask", "mask_visib"}) fs::create_directories(fs::path(scene_dir_) / sub);
    const fs::path models = fs::path(dir_) / "models";
    fs::create_directories(models);
    Json info = Json::object();
    for (const ExportClass& c : scene_.classes) {
      if (!c.mesh) continue;  // only the classes placed in this scene
      const fs::path ply = models / ("obj_" + padded(c.id, 6) + ".ply");
      if (!fs::exists(ply)) mesh::writePly(ply.string(), *c.mesh, 1000.0);  // millimetres
      const MeshBounds b = mesh::bounds(*c.mesh);
      const Eigen::Vector3d lo = b.min.cast<double>() * 1000.0, size = b.extent().cast<double>() * 1000.0;
      info[std::to_string(c.id)] = {{"diameter", mesh::diameter(*c.mesh) * 1000.0},
                                    {"min_x", lo.x()}, {"min_y", lo.y()}, {"min_z", lo.z()},
                                    {"size_x", size.x()}, {"size_y", size.y()}, {"size_z", size.z()}};
      addSymmetries(info[std::to_string(c.id)], c.symmetries);
    }
    writeJson((models / "models_info.json").string(), info, 1);
  }

  std::vector<std::string> frameFiles(int index) const override {
    std::vector<std::string> files = {image("rgb", index), image("depth", index), records_.path(index)};
    for (size_t k = 0; k < scene_.objects.size(); ++k) {
      files.push_back(mask("mask", index, int(k)));
      files.push_back(mask("mask_visib", index, int(k)));
    }
    return files;
  }

  std::string colorImagePath(int index) const override { return image("rgb", index); }

  void writeFrame(const ExportFrame& f, util::ThreadPool& jobs) override {
    jobs.submit([this, f] {
      const StageTimer timer(scene_.times, ExportTimes::kRecords);  // the stages below time themselves
      const LabelFrame& L = *f.labels;
      writeColorPng(image("rgb", f.index), f);
      writeDepthPng(image("depth", f.index), *f.frame, kDepthUnitsPerMetre);
      const Intrinsics& K = scene_.intrinsics;
      const Eigen::Isometry3d T_cw = f.T_world_camera.inverse();
      Json camera = {{"cam_K", Json::array({K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0})},
                     {"depth_scale", kDepthScaleMm},
                     {"cam_R_w2c", rowMajor(T_cw.rotation())},
                     {"cam_t_w2c", millimetres(T_cw.translation())}};
      Json gt = Json::array(), gt_info = Json::array();
      for (size_t k = 0; k < L.objects.size(); ++k) {
        const ObjectLabel& o = L.objects[k];
        writeMaskPng(mask("mask", f.index, int(k)), f.masks->amodal(k));
        writeMaskPng(mask("mask_visib", f.index, int(k)), f.masks->visible(k));
        gt.push_back({{"cam_R_m2c", rowMajor(o.T_camera_object.rotation())},
                      {"cam_t_m2c", millimetres(o.T_camera_object.translation())},
                      {"obj_id", int(o.class_id)}});
        gt_info.push_back({{"bbox_obj", box(o.bbox_obj)},
                           {"bbox_visib", box(o.bbox_visib)},
                           {"px_count_all", o.px_count_all},
                           {"px_count_valid", o.px_count_valid},
                           {"px_count_visib", o.px_count_visib},
                           {"visib_fract", o.visib_fract}});
      }
      records_.write(f.index, {{"camera", camera}, {"gt", gt}, {"gt_info", gt_info}});
    });
  }

  void finish() override {
    Json camera = Json::object(), gt = Json::object(), gt_info = Json::object();
    for (const auto& [index, r] : records_.readAll()) {
      const std::string key = std::to_string(index);
      camera[key] = r.at("camera");
      gt[key] = r.at("gt");
      gt_info[key] = r.at("gt_info");
    }
    writeJson((fs::path(scene_dir_) / "scene_camera.json").string(), camera, 1);
    writeJson((fs::path(scene_dir_) / "scene_gt.json").string(), gt, 2);
    writeJson((fs::path(scene_dir_) / "scene_gt_info.json").string(), gt_info, 2);
  }

 private:
  std::string image(const char* sub, int index) const {
    return (fs::path(scene_dir_) / sub / (padded(index, 6) + ".png")).string();
  }
  std::string mask(const char* sub, int index, int gt_id) const {
    return (fs::path(scene_dir_) / sub / (padded(index, 6) + "_" + padded(gt_id, 6) + ".png")).string();
  }

  ExportScene scene_;
  std::string dir_, scene_dir_;
  FrameRecords records_;
};

}  // namespace

std::unique_ptr<Exporter> makeBop(const ExportScene& scene) { return std::make_unique<BopExporter>(scene); }

}  // namespace vklabel::exporters::detail
