// The format writers on a tiny synthetic scene the label job rendered (ground truth known):
// LabelFusion files and poses, BOP's documented structure and units, COCO RLE against the BOP
// masks, and each format's limits.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <random>
#include <set>

#include "core/export/exporter.h"
#include "core/render/label_job.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/geometry.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "core/types/error.h"
#include "tests/support/label_scene.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using exporters::Format;
using test::LabelSceneTest;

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

TEST(ExportFormats, ParsesFormats) {
  EXPECT_EQ(exporters::parseFormats("coco,bop"), (std::vector<Format>{Format::Coco, Format::Bop}));
  EXPECT_EQ(exporters::parseFormats("labelfusion").size(), 1u);
  EXPECT_THROW(exporters::parseFormats("bop,bop"), Error);
  EXPECT_THROW(exporters::parseFormats("yolo"), Error);
  EXPECT_THROW(exporters::parseFormats(""), Error);
}

// An image's 0/1 pixels packed as the label rasteriser packs masks (exporters::BitMask).
struct PackedMask {
  explicit PackedMask(const ImageGray8& m)
      : words(size_t((m.width + 31) / 32) * size_t(m.height), 0u),
        mask{m.width, m.height, uint32_t((m.width + 31) / 32), nullptr} {
    for (int v = 0; v < m.height; ++v)
      for (int u = 0; u < m.width; ++u)
        if (m.at(u, v)) words[size_t(v) * mask.words_per_row + size_t(u) / 32] |= 1u << (u % 32);
    mask.words = words.data();
  }
  std::vector<uint32_t> words;
  exporters::BitMask mask;
};

std::vector<uint32_t> rle(const ImageGray8& m) { return exporters::cocoRle(PackedMask(m).mask); }

// bop_toolkit's binary_mask_to_rle, pixel by pixel in column-major order: the reference.
std::vector<uint32_t> referenceRle(const ImageGray8& m) {
  std::vector<uint32_t> counts;
  bool current = false;
  uint32_t run = 0;
  for (int u = 0; u < m.width; ++u)
    for (int v = 0; v < m.height; ++v) {
      if ((m.at(u, v) != 0) != current) {
        counts.push_back(run);
        current = !current;
        run = 0;
      }
      ++run;
    }
  counts.push_back(run);
  return counts;
}

TEST(ExportFormats, CocoRleIsColumnMajorStartingWithZeros) {
  // 2 rows x 3 columns:  0 1 1 / 1 1 0  -> column-major 0 1 | 1 1 | 1 0
  ImageGray8 m(3, 2, 0);
  m.at(1, 0) = m.at(2, 0) = m.at(0, 1) = m.at(1, 1) = 1;
  EXPECT_EQ(rle(m), (std::vector<uint32_t>{1, 4, 1}));
  m.at(0, 0) = 1;  // starts with a set pixel: a leading zero-length run
  EXPECT_EQ(rle(m), (std::vector<uint32_t>{0, 5, 1}));
  EXPECT_EQ(rle(ImageGray8(3, 2, 0)), (std::vector<uint32_t>{6}));
  EXPECT_EQ(rle(ImageGray8(3, 2, 1)), (std::vector<uint32_t>{0, 6}));
}

// The RLE reads only the mask's bounding box from the bits: on random blobs, boxes touching each
// border, single pixels and widths that are not a multiple of 32 it equals the per-pixel reference.
TEST(ExportFormats, CocoRleFromBitsMatchesThePerPixelReference) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const int w = 1 + int(rng() % 70), h = 1 + int(rng() % 40);
    ImageGray8 m(w, h, 0);
    const int x0 = int(rng() % uint32_t(w)), y0 = int(rng() % uint32_t(h));
    const int x1 = x0 + int(rng() % uint32_t(w - x0)), y1 = y0 + int(rng() % uint32_t(h - y0));
    const int density = int(rng() % 4);  // 0: one pixel; else a blob with holes
    if (density == 0) m.at(x0, y0) = 1;
    for (int v = y0; density && v <= y1; ++v)
      for (int u = x0; u <= x1; ++u) m.at(u, v) = uint8_t(int(rng() % 4) < density);
    ASSERT_EQ(rle(m), referenceRle(m)) << "trial " << trial << ": " << w << "x" << h;
    uint32_t total = 0;
    for (uint32_t c : rle(m)) total += c;
    EXPECT_EQ(total, uint32_t(w * h));
  }
}

TEST_F(LabelSceneTest, LabelFusionFilesAndPosesAreTheGroundTruth) {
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

TEST_F(LabelSceneTest, BopFollowsTheDocumentedFormat) {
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

TEST_F(LabelSceneTest, CocoAnnotationsAreTheVisibleMasks) {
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

TEST_F(LabelSceneTest, ClassIdBeyondLabelFusionsEightBits) {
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

// models_info.json carries the library's symmetries in BOP's units: a box with a discrete half
// turn (translation in mm), a can with the default continuous axis (z through its bounding box
// centre, offset in mm), and none for an object without symmetry.
TEST_F(LabelSceneTest, BopModelsInfoHasTheLibrarysSymmetries) {
  const fs::path s = variant("symmetries", [](auto&) {});
  const scene::Scene sc = scene::loadScene(s.string());
  const mesh::ObjectLibrary original = mesh::ObjectLibrary::load(sc.path(sc.files.library));
  mesh::ObjectLibrary lib;
  Eigen::Isometry3d half_turn = Eigen::Isometry3d::Identity();
  half_turn.linear() = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  half_turn.translation() = Eigen::Vector3d(0.02, 0.04, 0);
  for (ObjectClass c : original.objects()) {
    if (c.name == "003_cracker_box") {
      c.symmetry = Symmetry::Discrete;
      c.symmetries.discrete = {half_turn};
    } else if (c.name == "005_tomato_soup_can") {
      c.symmetry = Symmetry::Continuous;
    }
    lib.add(c);
  }
  lib.save((s / "symmetric_library.yaml").string());
  scene::Scene edited = sc;
  edited.files.library = "symmetric_library.yaml";
  scene::saveScene(edited);
  render::LabelJobOptions o;
  o.scene = s.string();
  o.formats = {Format::Bop};
  o.end_frame = 1;
  render::runLabelJob(ctx(), o);

  const json models = test::readJsonFile(s / "labels" / "bop" / "models" / "models_info.json");
  const json& box = models.at(std::to_string(lib.get("003_cracker_box").label));
  ASSERT_TRUE(box.contains("symmetries_discrete")) << box.dump();
  EXPECT_FALSE(box.contains("symmetries_continuous"));
  const std::vector<double> expected = {-1, 0, 0, 20, 0, -1, 0, 40, 0, 0, 1, 0, 0, 0, 0, 1};
  EXPECT_EQ(box.at("symmetries_discrete"), json::array({expected}));

  const ObjectClass& can_class = lib.get("005_tomato_soup_can");
  const json& can = models.at(std::to_string(can_class.label));
  ASSERT_TRUE(can.contains("symmetries_continuous")) << can.dump();
  EXPECT_FALSE(can.contains("symmetries_discrete"));
  ASSERT_EQ(can.at("symmetries_continuous").size(), 1u);
  const json& axis = can.at("symmetries_continuous")[0];
  EXPECT_EQ(axis.at("axis"), json::array({0.0, 0.0, 1.0}));
  const MeshBounds b = mesh::bounds(mesh::loadMesh(can_class.mesh_path));
  const Eigen::Vector3d centre_mm = 500.0 * (b.min + b.max).cast<double>();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(axis.at("offset")[i].get<double>(), centre_mm[i], 1e-9) << i;

  const json& mug = models.at(std::to_string(lib.get("025_mug").label));
  EXPECT_FALSE(mug.contains("symmetries_discrete") || mug.contains("symmetries_continuous")) << mug.dump();
}

}  // namespace
}  // namespace vklabel
