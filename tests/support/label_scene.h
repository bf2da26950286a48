#pragma once
// Helpers shared by the label job's and the writers' tests (tests/render, tests/export): the tiny
// synthetic scene and a fixture that renders it once, PNG header checks, file maps.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/export/exporter.h"
#include "core/io/trajectory_io.h"
#include "core/render/label_job.h"
#include "core/scene/scene.h"
#include "core/synth/synth.h"
#include "core/types/error.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace vklabel::test {

namespace fs = std::filesystem;

// 3 YCB objects, 5 frames at 160x120 with the sensor noise model on (dropouts exercise
// px_count_valid and visibility against missing depth).
inline synth::SynthConfig tinySceneConfig(const fs::path& models) {
  synth::SynthConfig c;
  c.models_dir = models.string();
  c.objects = {"003_cracker_box", "005_tomato_soup_can", "025_mug"};
  c.frames = 5;
  c.intrinsics = centredCamera(160, 120, 131.25);
  c.seed = 3;
  return c;
}

// Bit depth and colour type from a PNG's IHDR (colour type 0 = grey, 2 = RGB).
struct PngType {
  int bit_depth = 0, color_type = -1;
  bool operator==(const PngType& o) const { return bit_depth == o.bit_depth && color_type == o.color_type; }
};
inline PngType pngType(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char h[26] = {};
  in.read(h, sizeof(h));
  if (!in || std::string(h + 1, 3) != "PNG") return {};
  return {int(uint8_t(h[24])), int(uint8_t(h[25]))};
}
inline std::ostream& operator<<(std::ostream& os, const PngType& t) {
  return os << "(bit depth " << t.bit_depth << ", colour type " << t.color_type << ")";
}

inline nlohmann::json readJsonFile(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  return nlohmann::json::parse(in);
}

inline std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Every regular file under `dir` (relative path -> last write time).
inline std::map<std::string, fs::file_time_type> fileTimes(const fs::path& dir) {
  std::map<std::string, fs::file_time_type> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = e.last_write_time();
  return out;
}

// A tiny synthetic scene and a clean label-job export of it, for the label job's and the
// writers' tests.
class LabelSceneTest : public GpuTest {
 protected:
  // The scene and a clean export of it, made once per process in a folder named after the first
  // test that needs it: ctest runs each test in its own process, in parallel.
  void SetUp() override {
    if (!scene_.empty()) return;
    VKLABEL_REQUIRE_DATA(models, "ycb-models");
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    const fs::path dir = freshOutputDir("export-scene-" + name);
    synth::generate(ctx(), tinySceneConfig(models), (dir / "scene").string());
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
    const fs::path dir = freshOutputDir("export-bad-" + name) / "scene";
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

  // The scene (variant() with no edit) with a copy of its log beside it, to be edited:
  // {scene folder, log folder}.
  static std::pair<fs::path, fs::path> variantWithItsOwnLog(const std::string& name) {
    const fs::path scene = variant(name, [](std::vector<ObjectInstance>&) {});
    const fs::path log = scene.parent_path() / "log";
    scene::Scene s = scene::loadScene(scene.string());
    fs::copy(s.path(s.files.log), log, fs::copy_options::recursive);
    s.files.log = log.string();
    scene::saveScene(s);
    return {scene, log};
  }

  // Renders `scene` and expects an Error mentioning every part, with no labels folder left.
  void expectBadInput(const fs::path& scene, std::vector<exporters::Format> formats, std::initializer_list<std::string> parts) {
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

}  // namespace vklabel::test
