#include "core/io/camera_file.h"

#include <gtest/gtest.h>

#include "core/io/frame_source.h"
#include "tests/io/io_test_util.h"

namespace vklabel::test {
namespace {

using namespace vklabel::io;

TEST(CameraFile, ReadsOpen3dIntrinsicJson) {
  VKLABEL_REQUIRE_DATA(p, "open3d-rgbd/camera_primesense.json");
  const CameraFile c = readCameraFile(p.string());
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_EQ(c.fx, 525.0);
  EXPECT_EQ(c.fy, 525.0);
  EXPECT_EQ(c.cx, 319.5);
  EXPECT_EQ(c.cy, 239.5);
  EXPECT_FALSE(c.depth_units_per_metre);
}

TEST(CameraFile, ReadsSevenScenesIntrinsicsTxt) {
  VKLABEL_REQUIRE_DATA(p, "7scenes-redkitchen-seq01/camera-intrinsics.txt");
  const CameraFile c = readCameraFile(p.string());
  EXPECT_FALSE(c.width);  // a K matrix has no resolution
  EXPECT_EQ(c.fx, 585.0);
  EXPECT_EQ(c.fy, 585.0);
  EXPECT_EQ(c.cx, 320.0);
  EXPECT_EQ(c.cy, 240.0);
  const CameraModel m = c.toModel(CameraModel{});
  EXPECT_EQ(m.intrinsics.width, 640);  // from the defaults
}

TEST(CameraFile, YamlWriteReadIsExact) {
  const fs::path dir = freshOutputDir("io_camera_yaml");
  CameraModel m;
  m.intrinsics = Intrinsics{1280, 720, 912.4471435546875, 911.9810180664062, 655.1234, 361.0};
  m.depth_units_per_metre = 4000.0;
  m.fps = 29.97;
  CameraFile f = CameraFile::fromModel(m);
  f.klg_jpeg_channels = "rgb";
  f.color_registered = false;
  writeCameraFile((dir / "camera.yaml").string(), f);
  const CameraFile r = readCameraFile((dir / "camera.yaml").string());
  const CameraModel back = r.toModel(CameraModel{});
  EXPECT_EQ(back.intrinsics.width, 1280);
  EXPECT_EQ(back.intrinsics.height, 720);
  EXPECT_EQ(back.intrinsics.fx, m.intrinsics.fx);
  EXPECT_EQ(back.intrinsics.fy, m.intrinsics.fy);
  EXPECT_EQ(back.intrinsics.cx, m.intrinsics.cx);
  EXPECT_EQ(back.intrinsics.cy, m.intrinsics.cy);
  EXPECT_EQ(back.depth_units_per_metre, 4000.0);
  EXPECT_EQ(back.fps, 29.97);
  EXPECT_EQ(r.klg_jpeg_channels, "rgb");
  EXPECT_FALSE(back.color_registered);
}

// Whether colour is registered to depth: a YAML or JSON boolean, else the format's default (true;
// 7-Scenes false, its colour comes from another camera).
TEST(CameraFile, ColorRegisteredKeyAndFormatDefaults) {
  const fs::path dir = freshOutputDir("io_camera_registered");
  writeText(dir / "camera.json", R"({"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240,
                                     "color_registered": false})");
  EXPECT_EQ(readCameraFile((dir / "camera.json").string()).color_registered, false);
  EXPECT_FALSE(readCameraFile((dir / "camera.json").string()).toModel(CameraModel{}).color_registered);
  writeText(dir / "camera.yaml", "width: 640\nheight: 480\nfx: 500\nfy: 500\ncx: 320\ncy: 240\n");
  EXPECT_FALSE(readCameraFile((dir / "camera.yaml").string()).color_registered);
  EXPECT_TRUE(readCameraFile((dir / "camera.yaml").string()).toModel(CameraModel{}).color_registered);
  writeText(dir / "bad.yaml", "width: 640\nheight: 480\nfx: 500\nfy: 500\ncx: 320\ncy: 240\ncolor_registered: 1\n");
  expectError([&] { readCameraFile((dir / "bad.yaml").string()); },
              {"bad.yaml", "key 'color_registered'", "expected true or false", "'1'"});

  VKLABEL_REQUIRE_DATA(kitchen, "7scenes-redkitchen-seq01");
  EXPECT_FALSE(openLog(kitchen.string())->camera().color_registered);
}

TEST(CameraFile, JsonWithDepthScaleAlias) {
  const fs::path dir = freshOutputDir("io_camera_json");
  writeText(dir / "camera.json",
            R"({"width": 640, "height": 480, "fx": 500, "fy": 501, "cx": 320, "cy": 240,
                "depth_scale": 5000})");
  const CameraFile c = readCameraFile((dir / "camera.json").string());
  EXPECT_EQ(c.fy, 501.0);
  EXPECT_EQ(c.depth_units_per_metre, 5000.0);
  EXPECT_FALSE(c.fps);
}

TEST(CameraFileErrors, NameTheFileAndKey) {
  const fs::path dir = freshOutputDir("io_camera_errors");
  const std::string base = "width: 640\nheight: 480\nfx: 500\ncx: 320\ncy: 240\n";
  writeText(dir / "missing.yaml", base);
  expectError([&] { readCameraFile((dir / "missing.yaml").string()); },
              {"missing.yaml", "missing key 'fy'"});
  writeText(dir / "bad.yaml", base + "fy: fast\n");
  expectError([&] { readCameraFile((dir / "bad.yaml").string()); },
              {"bad.yaml", "key 'fy'", "expected a number", "fast"});
  writeText(dir / "unknown.yaml", base + "fy: 500\nk1: 0.1\n");
  expectError([&] { readCameraFile((dir / "unknown.yaml").string()); },
              {"unknown.yaml", "unknown key 'k1'"});
  writeText(dir / "metres.yaml", base + "fy: 500\ndepth_scale: 0.001\n");
  expectError([&] { readCameraFile((dir / "metres.yaml").string()); },
              {"metres.yaml", "depth_scale", "units per metre"});
  writeText(dir / "syntax.yaml", "width: 640\nheight: [480\n");
  expectError([&] { readCameraFile((dir / "syntax.yaml").string()); },
              {"syntax.yaml:", "YAML syntax error"});
  writeText(dir / "k.txt", "585 0 320\n0 585 240\n0 0\n");
  expectError([&] { readCameraFile((dir / "k.txt").string()); }, {"k.txt", "expected 9 numbers"});
  writeText(dir / "neg.json",
            R"({"width": 640, "height": -1, "fx": 1, "fy": 1, "cx": 0, "cy": 0})");
  expectError([&] { readCameraFile((dir / "neg.json").string()); },
              {"neg.json", "key 'height'", "positive whole number"});
  expectError([&] { readCameraFile((dir / "none.yaml").string()); }, {"none.yaml", "no such file"});
}

}  // namespace
}  // namespace vklabel::test
