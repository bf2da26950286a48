// The label job on a tiny synthetic scene: frame ranges, exact resume, and bad input that must
// fail before anything is written.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include <zlib.h>

#include "core/export/exporter.h"
#include "core/io/camera_file.h"
#include "core/io/files.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "core/render/label_job.h"
#include "core/scene/scene.h"
#include "core/types/error.h"
#include "tests/support/label_scene.h"

namespace vklabel::test {
namespace {

namespace fs = std::filesystem;
using exporters::Format;
using nlohmann::json;

TEST(LabelJob, ParsesFrameRanges) {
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

// Inserts a tEXt chunk after the IHDR chunk (the 33 bytes after the signature's 8): the pixels
// are the same, but no encoder of ours writes such a file.
void addTextChunk(const fs::path& png) {
  std::vector<uint8_t> b = io::readFileBytes(png.string());
  const std::string body = std::string("tEXt") + "Comment" + '\0' + "written by a camera";
  std::vector<uint8_t> chunk = {0, 0, 0, uint8_t(body.size() - 4)};
  chunk.insert(chunk.end(), body.begin(), body.end());
  const uint32_t crc = uint32_t(crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size())));
  for (int k = 3; k >= 0; --k) chunk.push_back(uint8_t(crc >> (8 * k)));
  b.insert(b.begin() + 33, chunk.begin(), chunk.end());
  io::writeFileAtomic(png.string(), b.data(), b.size());
}

// LabelFusion and BOP of `scene` into the folder beside it; returns that folder.
fs::path renderLabelFusionAndBop(gpu::Context& ctx, const fs::path& scene) {
  render::LabelJobOptions o;
  o.scene = scene.string();
  o.out_dir = (scene.parent_path() / "out").string();
  o.formats = {Format::LabelFusion, Format::Bop};
  render::runLabelJob(ctx, o);
  return o.out_dir;
}

// A log that stores 8-bit RGB PNGs: LabelFusion's _rgb.png and BOP's rgb/ are its files, copied
// byte for byte (chunks and all), not encoded again.
TEST_F(LabelSceneTest, ColourOfAPngLogIsCopiedNotEncoded) {
  const auto [scene, log] = variantWithItsOwnLog("stored-png");
  for (const auto& e : fs::directory_iterator(log / "rgb")) addTextChunk(e.path());
  const fs::path out = renderLabelFusionAndBop(ctx(), scene);
  const auto frames = io::openLog(log.string());
  for (size_t i = 0; i < frames->size(); ++i) {
    const Frame f = frames->read(i);
    ASSERT_EQ(f.color_stored.codec, StoredImage::Codec::Png) << "frame " << i;
    char lf[32], bop[16];
    std::snprintf(lf, sizeof(lf), "%010zu_rgb.png", i + 1);
    std::snprintf(bop, sizeof(bop), "%06zu.png", i);
      EXPECT_EQ(io::readFileBytes((out / "labelfusion" / "images" / lf).string()), f.color_stored.bytes) << "frame " << i;
    EXPECT_EQ(io::readFileBytes((out / "bop" / "train" / "000000" / "rgb" / bop).string()), f.color_stored.bytes)
        << "frame " << i;
  }
}

// A log whose depth files are PNGs in millimetres: LabelFusion's _depth.png is the log's file,
// chunks and all; BOP's depth, in 0.1 mm, is encoded. A frame with a sample of 65535 (no depth)
// is encoded in both, with 0 there.
TEST_F(LabelSceneTest, DepthOfAMillimetrePngLogIsCopiedNotEncoded) {
  const auto [scene, log] = variantWithItsOwnLog("stored-depth");
  std::string camera;
  {
    std::ifstream in(log / "camera.yaml");
    camera.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const std::string units = "depth_units_per_metre: 5000";
  ASSERT_NE(camera.find(units), std::string::npos) << camera;
  camera.replace(camera.find(units), units.size(), "depth_units_per_metre: 1000");
  io::writeFileAtomic((log / "camera.yaml").string(), camera.data(), camera.size());
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(log / "depth")) files.push_back(e.path());
  std::sort(files.begin(), files.end());  // frame order: the names are timestamps
  for (size_t i = 0; i < files.size(); ++i) {
    ImageU16 d = io::readPngU16(files[i].string());
    for (uint16_t& v : d.data) v = uint16_t((v + 2) / 5);  // 0.2 mm -> mm
    if (i == 0) d.data[0] = 65535;
    io::writePngU16(files[i].string(), d);
    addTextChunk(files[i]);
  }
  const fs::path out = renderLabelFusionAndBop(ctx(), scene);
  const auto frames = io::openLog(log.string());
  ASSERT_EQ(frames->size(), files.size());
  for (size_t i = 0; i < frames->size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    const Frame f = frames->read(i);
    char lf[32], bop[16];
    std::snprintf(lf, sizeof(lf), "%010zu_depth.png", i + 1);
    std::snprintf(bop, sizeof(bop), "%06zu.png", i);
    const std::string lf_path = (out / "labelfusion" / "images" / lf).string();
    const std::string bop_path = (out / "bop" / "train" / "000000" / "depth" / bop).string();
    const ImageU16 source = io::readPngU16(files[i].string());
    const ImageU16 bop_depth = io::readPngU16(bop_path);
    for (size_t p = 1; p < source.data.size(); p += 97)
      ASSERT_EQ(bop_depth.data[p], source.data[p] <= 6553 ? source.data[p] * 10 : 0) << "pixel " << p;
    EXPECT_NE(io::readFileBytes(bop_path), io::readFileBytes(files[i].string()));
    if (i == 0) {
      EXPECT_EQ(f.depth_stored.codec, StoredImage::Codec::None);
      EXPECT_EQ(io::readPngU16(lf_path).data[0], 0);
      EXPECT_EQ(bop_depth.data[0], 0);
      continue;
    }
    ASSERT_EQ(f.depth_stored.codec, StoredImage::Codec::Png);
    EXPECT_EQ(f.depth_stored_units_per_metre, 1000.0);
    EXPECT_EQ(io::readFileBytes(lf_path), io::readFileBytes(files[i].string()));
  }
}

TEST_F(LabelSceneTest, ResumeWritesExactlyTheMissingFrames) {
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

// The log is decoded on the pool ahead of the GPU: a frame that cannot be read stops the run with
// its file named, after every frame before it is written (so a re-run resumes there).
TEST_F(LabelSceneTest, UnreadableFrameStopsAfterTheFramesBeforeIt) {
  const fs::path dir = test::freshOutputDir("export-bad-frame");
  fs::copy(scene_, dir / "scene", fs::copy_options::recursive);
  std::ofstream(dir / "scene" / "log" / "rgb" / "000003.png", std::ios::binary | std::ios::trunc) << "not a PNG";
  render::LabelJobOptions o;
  o.scene = (dir / "scene").string();
  o.out_dir = (dir / "out").string();
  o.jobs = 2;
  try {
    render::runLabelJob(ctx(), o);
    ADD_FAILURE() << "no error for a corrupt colour image";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("000003.png"), std::string::npos) << e.what();
  }
  for (int i = 0; i < kFrames; ++i) {
    const std::string im = std::string(5, '0') + std::to_string(i);
    for (const fs::path& f : {dir / "out" / "bop" / "train" / "000000" / "rgb" / (im + ".png"),
                              dir / "out" / "bop" / ".frames" / (im + ".json"),
                              dir / "out" / "coco" / ".frames" / (im + ".json"),
                              dir / "out" / "labelfusion" / "images" / ("000000000" + std::to_string(i + 1) + "_poses.yaml")})
      EXPECT_EQ(fs::exists(f), i < 3) << f;
  }
}

TEST_F(LabelSceneTest, FrameRangeAndSingleFormats) {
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

// A trajectory of part of the log, as `fuse --start 1 --frames 3` writes: its frames render by
// default and when asked for, with the labels of the whole log's export; a range with frames it
// has no pose for is refused naming them, and a trajectory of another log is refused.
TEST_F(LabelSceneTest, TrajectoryOfPartOfTheLog) {
  const fs::path s = variant("partial", [](auto&) {});
  Trajectory traj = io::readTumTrajectory((s / "trajectory.txt").string());
  traj.poses = {traj.poses.begin() + 1, traj.poses.begin() + 4};
  io::writeTumTrajectory((s / "trajectory.txt").string(), traj);
  render::LabelJobOptions o;
  o.scene = s.string();
  std::vector<std::string> warnings;
  render::LabelJobObserver observer;
  observer.warning = [&](const std::string& w) { warnings.push_back(w); };
  const auto r = render::runLabelJob(ctx(), o, observer);
  EXPECT_EQ(r.rendered, 3);
  EXPECT_EQ(r.frames_in_range, 3);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("has poses for frames 1:4 of the log's 5: rendering those"), std::string::npos)
      << warnings[0];
  const fs::path out = s / "labels";
  const json gt = test::readJsonFile(out / "bop" / "train" / "000000" / "scene_gt.json");
  EXPECT_EQ(gt.size(), 3u);
  EXPECT_TRUE(gt.contains("1") && gt.contains("3") && !gt.contains("0") && !gt.contains("4")) << gt.dump();
  for (const char* f : {"bop/train/000000/mask_visib/000002_000001.png", "labelfusion/images/0000000003_labels.png"})
    EXPECT_EQ(test::readText(out / f), test::readText(clean_ / f)) << f;
  // LabelFusion's world is the first camera with a pose; the pose graph lists the posed frames.
  const std::string graph = test::readText(out / "labelfusion" / "posegraph.posegraph");
  EXPECT_EQ(std::count(graph.begin(), graph.end(), '\n'), 3);
  o.first_frame = 2;
  o.end_frame = 4;
  EXPECT_EQ(render::runLabelJob(ctx(), o).frames_in_range, 2);

  o.first_frame = 0;
  o.end_frame = 5;
  try {
    render::runLabelJob(ctx(), o);
    ADD_FAILURE() << "no error for frames without poses";
  } catch (const Error& e) {
    const std::string msg = e.what();
    for (const char* part : {"--frames 0:5: frames 0, 4 have no pose in", "trajectory.txt (its 3 poses are for "
                             "frames 1:4 of the log's 5); choose --frames within frames 1:4"})
      EXPECT_NE(msg.find(part), std::string::npos) << msg;
  }

  const fs::path other = variant("other-log", [](auto&) {});
  traj = io::readTumTrajectory((other / "trajectory.txt").string());
  for (auto& p : traj.poses) p.timestamp += 100.0;
  io::writeTumTrajectory((other / "trajectory.txt").string(), traj);
  expectBadInput(other, exporters::allFormats(), {"trajectory.txt: pose 1 (t = ", "is not within 0.02 s of any frame",
                                                 "is it this log's trajectory?"});
}

// --pixel-centre half renders as the integer convention does with the principal point moved by
// (-0.5, -0.5): the same labels and masks, byte for byte, and not those of the default.
TEST_F(LabelSceneTest, HalfPixelCentresShiftThePrincipalPoint) {
  render::LabelJobOptions half;
  half.scene = scene_.string();
  half.out_dir = test::freshOutputDir("export-half").string();
  half.formats = {Format::Bop, Format::LabelFusion};
  half.pixel_centre = render::PixelCentre::Half;
  render::runLabelJob(ctx(), half);

  const fs::path shifted = variant("shifted-camera", [](auto&) {});
  scene::Scene sc = scene::loadScene(shifted.string());
  io::CameraFile cam = io::readCameraFile((fs::path(sc.path(sc.files.log)) / "camera.yaml").string());
  cam.cx -= 0.5;
  cam.cy -= 0.5;
  io::writeCameraFile((shifted / "camera.yaml").string(), cam);
  sc.files.camera = "camera.yaml";
  scene::saveScene(sc);
  render::LabelJobOptions moved = half;
  moved.scene = shifted.string();
  moved.out_dir = test::freshOutputDir("export-shifted").string();
  moved.pixel_centre = render::PixelCentre::Integer;
  render::runLabelJob(ctx(), moved);

  int compared = 0, differ_from_integer = 0;
  for (const auto& [rel, t] : test::fileTimes(half.out_dir)) {
    if (rel.find("mask") == std::string::npos && rel.find("_labels.png") == std::string::npos) continue;
    ++compared;
    EXPECT_EQ(test::readText(fs::path(half.out_dir) / rel), test::readText(fs::path(moved.out_dir) / rel)) << rel;
    differ_from_integer += test::readText(fs::path(half.out_dir) / rel) != test::readText(clean_ / rel);
  }
  EXPECT_EQ(compared, kFrames * (2 * kObjects + 2));  // mask, mask_visib per object; _labels, _color_labels
  EXPECT_GT(differ_from_integer, 0);
  // The written camera is the log's in both conventions.
  EXPECT_EQ(test::readText(fs::path(half.out_dir) / "bop/train/000000/scene_camera.json"),
            test::readText(clean_ / "bop/train/000000/scene_camera.json"));
}

TEST_F(LabelSceneTest, MissingMeshLibraryEntryAndNonRigidPose) {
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
}  // namespace vklabel::test
