// `vklabel render`'s pipeline and exporters on a tiny synthetic scene (ground truth known):
// LabelFusion files and poses, BOP's documented structure and units, COCO RLE against the BOP
// masks, exact resume, and bad input that must fail before anything is written.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <set>

#include "core/export/exporter.h"
#include "core/render/label_job.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/geometry.h"
#include "core/mesh/mesh_io.h"
#include "core/scene/scene.h"
#include "core/types/error.h"
#include "tests/export/export_test_util.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using exporters::Format;

class ExportTest : public test::GpuTest {
 protected:
  // The scene and a clean export of it, made once per process in a folder named after the first
  // test that needs it: ctest runs each test in its own process, in parallel.
  void SetUp() override {
    if (!scene_.empty()) return;
    const fs::path models = test::dataPath("ycb-models");
    if (models.empty()) GTEST_SKIP() << "needs ../shared/data/ycb-models";
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    const fs::path dir = test::freshOutputDir("export-scene-" + name);
    synth::generate(ctx(), test::tinySceneConfig(models), (dir / "scene").string());
    render::LabelJobOptions o;
    o.scene = (dir / "scene").string();
    o.out_dir = (dir / "clean").string();
    o.jobs = 2;
    summary_ = render::runLabelJob(ctx(), o);
    scene_ = dir / "scene";
    clean_ = dir / "clean";
  }

  // T_camera_object of object k in frame i from the ground truth (trajectory.txt, objects.yaml).
  static Eigen::Isometry3d truth(size_t i, size_t k) {
    const Trajectory t = io::readTumTrajectory((scene_ / "trajectory.txt").string());
    const auto objects = scene::loadObjects((scene_ / "objects.yaml").string());
    return t.poses[i].T_world_camera.inverse() * objects[k].T_world_object;
  }

  // A copy of the scene folder's files (the log is shared by absolute path) with changes.
  using ObjectsEdit = std::function<void(std::vector<ObjectInstance>&)>;
  static fs::path variant(const std::string& name, const ObjectsEdit& edit_objects, bool keep_library = true,
                          int trajectory_poses = -1) {
    const fs::path dir = test::freshOutputDir("export-bad-" + name) / "scene";
    scene::Scene s = scene::loadScene(scene_.string());
    auto objects = scene::loadObjects(s.path(s.files.objects));
    edit_objects(objects);
    Trajectory traj = io::readTumTrajectory(s.path(s.files.trajectory));
    if (trajectory_poses >= 0) traj.poses.resize(size_t(trajectory_poses));
    s.files.log = s.path(s.files.log);
    s.files.library = keep_library ? s.path(s.files.library) : "";
    s.folder = dir.string();
    scene::saveScene(s);
    scene::saveObjects((dir / "objects.yaml").string(), objects);
    io::writeTumTrajectory((dir / "trajectory.txt").string(), traj);
    return dir;
  }

  // Renders `scene` and expects an Error mentioning every part, with no labels folder left.
  void expectBadInput(const fs::path& scene, std::vector<Format> formats, std::initializer_list<std::string> parts) {
    render::LabelJobOptions o;
    o.scene = scene.string();
    o.formats = formats;
    try {
      render::runLabelJob(ctx(), o);
      ADD_FAILURE() << "no error for " << scene;
    } catch (const Error& e) {
      const std::string msg = e.what();
      for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
    }
    EXPECT_FALSE(fs::exists(scene / "labels")) << "nothing may be written on bad input";
  }

  static inline fs::path scene_, clean_;
  static inline render::LabelJobResult summary_;
  static constexpr int kFrames = 5;
  static constexpr int kObjects = 3;
};

void expectPoseNear(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol, const std::string& what) {
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), tol)
      << what << "\n" << a.matrix() << "\nvs\n" << b.matrix();
}

// LabelFusion's [[x, y, z], [w, x, y, z]].
Eigen::Isometry3d fromLabelFusionPose(const YAML::Node& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << pose[0][0].as<double>(), pose[0][1].as<double>(), pose[0][2].as<double>();
  T.linear() = Eigen::Quaterniond(pose[1][0].as<double>(), pose[1][1].as<double>(), pose[1][2].as<double>(),
                                  pose[1][3].as<double>())
                   .toRotationMatrix();
  return T;
}

// BOP's row-major rotation and millimetre translation, checked orthonormal.
Eigen::Isometry3d fromBop(const json& R, const json& t) {
  EXPECT_EQ(R.size(), 9u);
  EXPECT_EQ(t.size(), 3u);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 9; ++i) T.linear()(i / 3, i % 3) = R[size_t(i)].get<double>();
  for (int i = 0; i < 3; ++i) T.translation()[i] = t[size_t(i)].get<double>() / 1000.0;
  EXPECT_LT((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-9);
  return T;
}

std::string pad(int v, int n) {
  std::string s = std::to_string(v);
  return std::string(size_t(n) - s.size(), '0') + s;
}

TEST(ExportFormats, ParsesFormatsAndFrameRanges) {
  EXPECT_EQ(exporters::parseFormats("coco,bop"), (std::vector<Format>{Format::Coco, Format::Bop}));
  EXPECT_EQ(exporters::parseFormats("labelfusion").size(), 1u);
  EXPECT_THROW(exporters::parseFormats("bop,bop"), Error);
  EXPECT_THROW(exporters::parseFormats("yolo"), Error);
  EXPECT_THROW(exporters::parseFormats(""), Error);
  int a = -5, b = -5;
  render::parseFrameRange("3:7", &a, &b);
  EXPECT_EQ(a, 3);
  EXPECT_EQ(b, 7);
  render::parseFrameRange("4:", &a, &b);
  EXPECT_EQ(a, 4);
  EXPECT_EQ(b, -1);
  render::parseFrameRange(":2", &a, &b);
  EXPECT_EQ(a, 0);
  EXPECT_EQ(b, 2);
  render::parseFrameRange("9", &a, &b);
  EXPECT_EQ(a, 9);
  EXPECT_EQ(b, 10);
  for (const char* bad : {"5:5", "7:3", "a:b", "-1:4", "1:2:3"})
    EXPECT_THROW(render::parseFrameRange(bad, &a, &b), Error) << bad;
}

TEST(ExportFormats, CocoRleIsColumnMajorStartingWithZeros) {
  // 2 rows x 3 columns:  0 1 1 / 1 1 0  -> column-major 0 1 | 1 1 | 1 0
  ImageGray8 m(3, 2, 0);
  m.at(1, 0) = m.at(2, 0) = m.at(0, 1) = m.at(1, 1) = 1;
  EXPECT_EQ(exporters::cocoRle(m), (std::vector<uint32_t>{1, 4, 1}));
  m.at(0, 0) = 1;  // starts with a set pixel: a leading zero-length run
  EXPECT_EQ(exporters::cocoRle(m), (std::vector<uint32_t>{0, 5, 1}));
  EXPECT_EQ(exporters::cocoRle(ImageGray8(3, 2, 0)), (std::vector<uint32_t>{6}));
  EXPECT_EQ(exporters::cocoRle(ImageGray8(3, 2, 1)), (std::vector<uint32_t>{0, 6}));
}

TEST_F(ExportTest, LabelFusionFilesAndPosesAreTheGroundTruth) {
  EXPECT_EQ(summary_.rendered, kFrames);
  const fs::path lf = clean_ / "labelfusion";
  const Trajectory traj = io::readTumTrajectory((scene_ / "trajectory.txt").string());
  const auto objects = scene::loadObjects((scene_ / "objects.yaml").string());
  auto log = io::openLog((scene_ / "log").string());
  const Eigen::Isometry3d T_cam0_world = traj.poses[0].T_world_camera.inverse();

  // posegraph: "t x y z qx qy qz qw", camera -> first camera.
  std::istringstream graph(test::readText(lf / "posegraph.posegraph"));
  std::vector<double> stamps;
  for (int i = 0; i < kFrames; ++i) {
    double t, x, y, z, qx, qy, qz, qw;
    ASSERT_TRUE(graph >> t >> x >> y >> z >> qx >> qy >> qz >> qw) << "line " << i + 1;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(qw, qx, qy, qz).toRotationMatrix();
    T.translation() << x, y, z;
    expectPoseNear(T, T_cam0_world * traj.poses[size_t(i)].T_world_camera, 1e-9,
                   "posegraph line " + std::to_string(i + 1));
    stamps.push_back(t);
  }
  const YAML::Node reg = YAML::LoadFile((lf / "registration_result.yaml").string());
  ASSERT_EQ(reg.size(), size_t(kObjects));

  for (int i = 0; i < kFrames; ++i) {
    const std::string base = (lf / "images" / pad(i + 1, 10)).string();  // LabelFusion numbers from 1
    EXPECT_EQ(test::pngType(base + "_rgb.png"), (test::PngType{8, 2}));
    EXPECT_EQ(test::pngType(base + "_depth.png"), (test::PngType{16, 0}));
    EXPECT_EQ(test::pngType(base + "_labels.png"), (test::PngType{8, 0}));
    EXPECT_EQ(test::pngType(base + "_color_labels.png"), (test::PngType{8, 2}));
    // LabelFusion's lookup: searchsorted(int(t * 1e6), utime) must land on this frame's pose.
    const long long utime = std::stoll(test::readText(base + "_utime.txt"));
    EXPECT_EQ((long long)(stamps[size_t(i)] * 1e6), utime) << "frame " << i;

    const Frame frame = log->read(size_t(i));
    const ImageU16 depth_mm = io::readPngU16(base + "_depth.png");
    for (size_t p = 0; p < depth_mm.data.size(); ++p)
      ASSERT_NEAR(depth_mm.data[p], std::round(frame.depth.data[p] * 1000.0), 0.5) << "depth is uint16 mm";
    EXPECT_EQ(io::readPngRgb8(base + "_rgb.png").data, frame.color.data);

    const ImageGray8 labels = io::readPngGray8(base + "_labels.png");
    std::map<int, size_t> count;
    for (uint8_t l : labels.data) ++count[l];
    const YAML::Node poses = YAML::LoadFile(base + "_poses.yaml");
    size_t listed = 0;
    for (size_t k = 0; k < objects.size(); ++k) {
      const auto& o = objects[k];
      if (!count.count(o.class_id)) {
        EXPECT_FALSE(poses[o.object]) << o.object << " has no pixels in frame " << i;
        continue;
      }
      ++listed;
      ASSERT_TRUE(poses[o.object]) << o.object << " frame " << i;
      EXPECT_EQ(poses[o.object]["label"].as<int>(), o.class_id);
      EXPECT_EQ(poses[o.object]["num_pixels"].as<size_t>(), count[o.class_id]);
      const Eigen::Isometry3d T_co = fromLabelFusionPose(poses[o.object]["pose"]);
      expectPoseNear(T_co, truth(size_t(i), k), 1e-9, o.object + " frame " + std::to_string(i));
      // LabelFusion's own composition: object -> first camera, then first camera -> camera.
      const Eigen::Isometry3d T_cam0_object = fromLabelFusionPose(reg[o.object]["pose"]);
      expectPoseNear((T_cam0_world * traj.poses[size_t(i)].T_world_camera).inverse() * T_cam0_object, T_co, 1e-9,
                     "registration_result composed");
      EXPECT_EQ(reg[o.object]["filename"].as<std::string>(), objects[k].mesh_path);
    }
    EXPECT_EQ(poses.size(), listed);
    EXPECT_GT(listed, 0u);
  }
}

TEST_F(ExportTest, BopFollowsTheDocumentedFormat) {
  const fs::path bop = clean_ / "bop", sc = bop / "train" / "000000";
  const json cam = test::readJsonFile(sc / "scene_camera.json");
  const json gt = test::readJsonFile(sc / "scene_gt.json");
  const json info = test::readJsonFile(sc / "scene_gt_info.json");
  const Trajectory traj = io::readTumTrajectory((scene_ / "trajectory.txt").string());
  const auto objects = scene::loadObjects((scene_ / "objects.yaml").string());
  auto log = io::openLog((scene_ / "log").string());
  const Intrinsics K = log->camera().intrinsics;
  ASSERT_EQ(cam.size(), size_t(kFrames));
  ASSERT_EQ(gt.size(), size_t(kFrames));
  ASSERT_EQ(info.size(), size_t(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    const std::string id = std::to_string(i);
    const json& c = cam.at(id);
    EXPECT_EQ(c.at("cam_K"), json({K.fx, 0.0, K.cx, 0.0, K.fy, K.cy, 0.0, 0.0, 1.0}));
    EXPECT_EQ(c.at("depth_scale").get<double>(), 0.1);
    expectPoseNear(fromBop(c.at("cam_R_w2c"), c.at("cam_t_w2c")), traj.poses[size_t(i)].T_world_camera.inverse(), 1e-9,
                   "cam_*_w2c");
    // Depth PNG * depth_scale = millimetres.
    const ImageU16 d = io::readPngU16((sc / "depth" / (pad(i, 6) + ".png")).string());
    const Frame frame = log->read(size_t(i));
    for (size_t p = 0; p < d.data.size(); ++p)
      ASSERT_NEAR(d.data[p] * 0.1, frame.depth.data[p] * 1000.0, 0.05 + 1e-4 * d.data[p]);
    EXPECT_EQ(test::pngType(sc / "rgb" / (pad(i, 6) + ".png")), (test::PngType{8, 2}));

    ASSERT_EQ(gt.at(id).size(), size_t(kObjects));
    ASSERT_EQ(info.at(id).size(), size_t(kObjects));
    for (int k = 0; k < kObjects; ++k) {
      const json& g = gt.at(id)[size_t(k)];
      EXPECT_EQ(g.at("obj_id").get<int>(), objects[size_t(k)].class_id);
      expectPoseNear(fromBop(g.at("cam_R_m2c"), g.at("cam_t_m2c")), truth(size_t(i), size_t(k)), 1e-9, "cam_*_m2c");
      const json& gi = info.at(id)[size_t(k)];
      for (const char* key :
           {"bbox_obj", "bbox_visib", "px_count_all", "px_count_valid", "px_count_visib", "visib_fract"})
        EXPECT_TRUE(gi.contains(key)) << key;
      const std::string m = pad(i, 6) + "_" + pad(k, 6) + ".png";
      for (const char* sub : {"mask", "mask_visib"}) {
        const fs::path p = sc / sub / m;
        EXPECT_EQ(test::pngType(p), (test::PngType{8, 0})) << p;
        const ImageGray8 mask = io::readPngGray8(p.string());
        size_t on = 0;
        int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
        for (int v = 0; v < mask.height; ++v)
          for (int u = 0; u < mask.width; ++u) {
            const uint8_t val = mask.at(u, v);
            ASSERT_TRUE(val == 0 || val == 255) << p << " has value " << int(val);
            if (val) ++on, x0 = std::min(x0, u), y0 = std::min(y0, v), x1 = std::max(x1, u), y1 = std::max(y1, v);
          }
        if (std::string(sub) == "mask_visib") {
          EXPECT_EQ(on, gi.at("px_count_visib").get<size_t>()) << p;
          // bop_toolkit's calc_2d_bbox: width = max_x - min_x.
          const json box = on ? json({x0, y0, x1 - x0, y1 - y0}) : json({-1, -1, -1, -1});
          EXPECT_EQ(gi.at("bbox_visib"), box) << p;
        } else {
          EXPECT_LE(on, gi.at("px_count_all").get<size_t>()) << "px_count_all counts the enlarged canvas";
        }
      }
      const double all = gi.at("px_count_all").get<double>(), visib = gi.at("px_count_visib").get<double>();
      EXPECT_LE(gi.at("px_count_valid").get<double>(), all);
      EXPECT_NEAR(gi.at("visib_fract").get<double>(), all > 0 ? visib / all : 0.0, 1e-12);
    }
  }
  // Models in millimetres, with models_info in millimetres.
  const json models = test::readJsonFile(bop / "models" / "models_info.json");
  std::set<int> classes;
  for (const auto& o : objects) classes.insert(o.class_id);
  ASSERT_EQ(models.size(), classes.size());
  for (const auto& o : objects) {
    const json& mi = models.at(std::to_string(o.class_id));
    const Mesh metres = mesh::loadMesh(o.mesh_path);
    const Mesh mm = mesh::loadMesh((bop / "models" / ("obj_" + pad(o.class_id, 6) + ".ply")).string());
    EXPECT_NEAR(mi.at("diameter").get<double>(), mesh::diameter(metres) * 1000.0, 1e-6);
    EXPECT_NEAR(mesh::diameter(mm), mi.at("diameter").get<double>(), 1e-3) << "PLY in mm";
    const MeshBounds b = mesh::bounds(metres);
    EXPECT_NEAR(mi.at("min_x").get<double>(), b.min.x() * 1000.0, 1e-3);
    EXPECT_NEAR(mi.at("size_z").get<double>(), b.extent().z() * 1000.0, 1e-3);
  }
}

TEST_F(ExportTest, CocoAnnotationsAreTheVisibleMasks) {
  const json coco = test::readJsonFile(clean_ / "coco" / "instances.json");
  const json info = test::readJsonFile(clean_ / "bop" / "train" / "000000" / "scene_gt_info.json");
  ASSERT_EQ(coco.at("images").size(), size_t(kFrames));
  EXPECT_EQ(coco.at("categories").size(), size_t(kObjects)) << "the synth library holds the placed objects";
  const auto objects = scene::loadObjects((scene_ / "objects.yaml").string());
  int expected_id = 1;
  for (const json& a : coco.at("annotations")) {
    EXPECT_EQ(a.at("id").get<int>(), expected_id++);
    const int im = a.at("image_id").get<int>();
    const json& img = coco.at("images")[size_t(im)];
    EXPECT_EQ(img.at("file_name").get<std::string>(), "../bop/train/000000/rgb/" + pad(im, 6) + ".png");
    EXPECT_TRUE(fs::exists(clean_ / "coco" / img.at("file_name").get<std::string>()));
    size_t k = 0;
    while (objects[k].class_id != a.at("category_id").get<int>()) ++k;
    // Decode the RLE (column-major, runs alternate starting with zeros) and compare.
    const ImageGray8 mask = io::readPngGray8(
        (clean_ / "bop" / "train" / "000000" / "mask_visib" / (pad(im, 6) + "_" + pad(int(k), 6) + ".png")).string());
    const json& seg = a.at("segmentation");
    EXPECT_EQ(seg.at("size"), json({mask.height, mask.width}));
    std::vector<uint8_t> decoded;
    uint8_t value = 0;
    for (const auto& run : seg.at("counts")) {
      decoded.insert(decoded.end(), run.get<size_t>(), value);
      value ^= 1;
    }
    ASSERT_EQ(decoded.size(), mask.pixels());
    size_t area = 0;
    for (int u = 0, p = 0; u < mask.width; ++u)
      for (int v = 0; v < mask.height; ++v, ++p) {
        ASSERT_EQ(decoded[size_t(p)] ? 255 : 0, mask.at(u, v))
            << "annotation " << a.at("id") << " pixel " << u << "," << v;
        area += decoded[size_t(p)];
      }
    EXPECT_EQ(a.at("area").get<size_t>(), area);
    EXPECT_EQ(a.at("iscrowd").get<int>(), 0);
    const double vf = info.at(std::to_string(im))[k].at("visib_fract").get<double>();
    EXPECT_EQ(a.at("ignore").get<bool>(), vf < 0.1);
  }
  EXPECT_GT(expected_id, kFrames) << "most objects are visible in most frames";
}

TEST_F(ExportTest, ResumeWritesExactlyTheMissingFrames) {
  const fs::path out = test::freshOutputDir("export-resume");
  render::LabelJobOptions o;
  o.scene = scene_.string();
  o.out_dir = out.string();
  o.jobs = 2;
  render::runLabelJob(ctx(), o);
  // As if killed: frame 1 lost a BOP mask, frame 3 its LabelFusion poses, frame 4 its COCO record;
  // the per-scene files were never written.
  fs::remove(out / "bop" / "train" / "000000" / "mask_visib" / "000001_000002.png");
  fs::remove(out / "labelfusion" / "images" / "0000000004_poses.yaml");
  fs::remove(out / "coco" / ".frames" / "000004.json");
  for (const char* f : {"bop/train/000000/scene_gt.json", "bop/train/000000/scene_gt_info.json",
                        "bop/train/000000/scene_camera.json", "coco/instances.json"})
    fs::remove(out / f);
  const fs::path stale = out / "bop" / "train" / "000000" / "rgb" / "000001.png.tmp-12345";  // a killed write
  std::ofstream(stale) << "half a PNG";
  const auto before = test::fileTimes(out);
  const auto s = render::runLabelJob(ctx(), o);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(s.rendered, 3);
  EXPECT_EQ(s.skipped, 2);
  const auto after = test::fileTimes(out);
  auto frameOf = [](const std::string& rel) -> int {  // log frame of a per-frame file, -1 otherwise
    const std::string name = fs::path(rel).filename().string();
    if (rel.rfind("labelfusion/images/", 0) == 0) return std::stoi(name.substr(0, 10)) - 1;
    if (rel.find("/rgb/") != std::string::npos || rel.find("/depth/") != std::string::npos ||
        rel.find("/mask") != std::string::npos || rel.find(".frames/0") != std::string::npos)
      return std::stoi(name.substr(0, 6));
    return -1;
  };
  for (const auto& [rel, t] : after) {
    const int f = frameOf(rel);
    EXPECT_EQ(rel.find(".tmp-"), std::string::npos) << rel;
    if (f < 0) continue;
    const bool rewritten = !before.count(rel) || before.at(rel) != t;
    EXPECT_EQ(rewritten, f == 1 || f == 3 || f == 4) << rel;
  }
  // The per-scene files equal an uninterrupted run's, byte for byte.
  for (const char* f : {"bop/train/000000/scene_gt.json", "bop/train/000000/scene_gt_info.json",
                        "bop/train/000000/scene_camera.json", "bop/models/models_info.json", "coco/instances.json",
                        "labelfusion/posegraph.posegraph", "labelfusion/registration_result.yaml"})
    EXPECT_EQ(test::readText(out / f), test::readText(clean_ / f)) << f;
  EXPECT_EQ(test::fileTimes(out).size(), test::fileTimes(clean_).size());
  // A complete export is not rendered again.
  EXPECT_EQ(render::runLabelJob(ctx(), o).rendered, 0);
  // Other inputs (here the visibility delta) invalidate every frame.
  o.visibility_delta_m = 0.03;
  EXPECT_EQ(render::runLabelJob(ctx(), o).rendered, kFrames);
}

TEST_F(ExportTest, FrameRangeAndSingleFormats) {
  const fs::path out = test::freshOutputDir("export-range");
  render::LabelJobOptions o;
  o.scene = scene_.string();
  o.out_dir = out.string();
  o.formats = {Format::Coco};
  o.first_frame = 1;
  o.end_frame = 3;
  render::runLabelJob(ctx(), o);
  EXPECT_FALSE(fs::exists(out / "bop"));
  EXPECT_FALSE(fs::exists(out / "labelfusion"));
  const json coco = test::readJsonFile(out / "coco" / "instances.json");
  ASSERT_EQ(coco.at("images").size(), 2u);
  EXPECT_EQ(coco.at("images")[0].at("id"), 1);
  // Without BOP or LabelFusion COCO writes its own images.
  EXPECT_EQ(coco.at("images")[1].at("file_name"), "images/000002.png");
  EXPECT_EQ(test::pngType(out / "coco" / "images" / "000002.png"), (test::PngType{8, 2}));
  // COCO beside LabelFusion points at its _rgb.png.
  o.formats = {Format::LabelFusion, Format::Coco};
  o.out_dir = test::freshOutputDir("export-range-lf").string();
  render::runLabelJob(ctx(), o);
  EXPECT_EQ(test::readJsonFile(fs::path(o.out_dir) / "coco" / "instances.json").at("images")[0].at("file_name"),
            "../labelfusion/images/0000000002_rgb.png");
  o.end_frame = 99;
  EXPECT_THROW(render::runLabelJob(ctx(), o), Error);
}

TEST_F(ExportTest, ClassIdBeyondLabelFusionsEightBits) {
  const fs::path s = variant(
      "classid", [](auto& objects) { objects[1].class_id = 300; }, /*keep_library=*/false);
  expectBadInput(s, {Format::Bop, Format::LabelFusion},
                 {"labelfusion", "005_tomato_soup_can", "class id 300", "1..255"});
  // BOP and COCO take 16-bit class ids.
  render::LabelJobOptions o;
  o.scene = s.string();
  o.formats = {Format::Bop, Format::Coco};
  o.first_frame = 0;
  o.end_frame = 1;
  render::runLabelJob(ctx(), o);
  EXPECT_TRUE(fs::exists(s / "labels" / "bop" / "models" / "obj_000300.ply"));
}

TEST_F(ExportTest, TrajectoryShorterThanTheLog) {
  const fs::path s = variant("trajectory", [](auto&) {}, true, 3);
  expectBadInput(s, exporters::allFormats(), {"trajectory.txt has 3 poses for 5 frames"});
}

TEST_F(ExportTest, MissingMeshLibraryEntryAndNonRigidPose) {
  const fs::path mesh = variant("mesh", [](auto& objects) { objects[2].mesh_path = "/nonexistent/mug.obj"; });
  expectBadInput(mesh, exporters::allFormats(), {"object 3", "025_mug", "/nonexistent/mug.obj"});
  const fs::path lib = variant("library", [](auto& objects) { objects[0].object = "999_unknown"; });
  expectBadInput(lib, exporters::allFormats(), {"object 1", "999_unknown", "not in the object library"});
  // A scaled pose in objects.yaml (written by hand: saveObjects only takes rigid poses).
  const fs::path rigid = variant("rigid", [](auto&) {});
  std::string text = test::readText(rigid / "objects.yaml");
  const size_t at = text.find("T_world_object: [") + 17;
  text.replace(at, text.find(',', at) - at, "2");
  std::ofstream(rigid / "objects.yaml") << text;
  expectBadInput(rigid, exporters::allFormats(), {"object 1", "not orthonormal"});
}

}  // namespace
}  // namespace vklabel
