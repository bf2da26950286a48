// Golden images of the label rasteriser (graphics pipeline and compute rasteriser): class and
// instance colours and depth of a fixed scene, compared with the PNGs in tests/render/golden/
// with a per-pixel tolerance. On failure the
// actual and diff images are written to <build>/test-output/golden/. Approval step after an
// intended change: run with VKLABEL_UPDATE_GOLDEN=1, look at the new PNGs, commit them.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "core/export/label_colors.h"
#include "core/io/image_io.h"
#include "core/render/label_renderer.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/raycast.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using GoldenTest = test::GpuTest;

const fs::path kGoldenDir = fs::path(VKLABEL_SOURCE_DIR) / "tests" / "render" / "golden";

// Compares `actual` with the golden PNG `name`: at most `max_bad` pixels may differ by more
// than `tolerance` in any channel. `tag` names the renderer in the failure output; only the
// first (untagged) one updates the golden images.
void expectGolden(const ImageRgb8& actual, const std::string& name, int tolerance, size_t max_bad,
                  const std::string& tag = "") {
  const fs::path golden = kGoldenDir / name;
  if (std::getenv("VKLABEL_UPDATE_GOLDEN") && tag.empty()) {
    io::writePngRgb8(golden.string(), actual);
    GTEST_SKIP() << "updated " << golden;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " missing: run with VKLABEL_UPDATE_GOLDEN=1 to create it";
  const ImageRgb8 expected = io::readPngRgb8(golden.string());
  ASSERT_EQ(expected.width, actual.width);
  ASSERT_EQ(expected.height, actual.height);
  ImageRgb8 diff(actual.width, actual.height);
  size_t bad = 0;
  for (size_t i = 0; i < actual.pixels(); ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(actual.data[i * 3 + c]) - int(expected.data[i * 3 + c])));
    const bool off = worst > tolerance;
    bad += off;
    diff.data[i * 3] = off ? 255 : uint8_t(expected.data[i * 3] / 4);
    diff.data[i * 3 + 1] = uint8_t(expected.data[i * 3 + 1] / 4);
    diff.data[i * 3 + 2] = uint8_t(expected.data[i * 3 + 2] / 4);
  }
  if (bad > max_bad) {
    const fs::path out = test::freshOutputDir("golden-" + tag + name);
    io::writePngRgb8((out / ("actual-" + name)).string(), actual);
    io::writePngRgb8((out / ("diff-" + name)).string(), diff);
    ADD_FAILURE() << name << ": " << bad << " pixels differ by more than " << tolerance << " (allowed " << max_bad
                  << "); actual and diff images in " << out;
  }
}

ImageRgb8 depthImage(const ImageF32& d, float near_m, float far_m) {
  ImageRgb8 out(d.width, d.height, 0);
  for (size_t i = 0; i < d.pixels(); ++i) {
    if (d.data[i] <= 0) continue;
    const uint8_t g = uint8_t(std::clamp(255.0f * (far_m - d.data[i]) / (far_m - near_m), 0.0f, 255.0f));
    out.data[i * 3] = out.data[i * 3 + 1] = out.data[i * 3 + 2] = g;
  }
  return out;
}

TEST_F(GoldenTest, LabelsAndDepthOfAFixedScene) {
  Intrinsics K;
  K.width = 128, K.height = 96, K.fx = K.fy = 120, K.cx = 63.5, K.cy = 47.5;
  const Mesh box = test::makeBox({0.12f, 0.09f, 0.1f}), sphere = test::makeSphere(0.05f), slab = test::makeBox({0.4f, 0.3f, 0.02f});
  auto pose = [](double x, double y, double z, double a) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
    T.translation() << x, y, z;
    return T;
  };
  // The full mode (graphics pipeline), then the labels + depth mode's compute rasteriser against
  // the same images.
  for (const auto& [tag, config] :
       {std::pair<std::string, render::LabelRendererConfig>{"", {.intrinsics = K}},
        std::pair<std::string, render::LabelRendererConfig>{
            "compute-", {.intrinsics = K, .mode = render::LabelMode::LabelsDepth, .raster = render::LabelRaster::Compute}}}) {
    render::LabelRenderer r(ctx(), config);
    r.addMesh(box), r.addMesh(sphere), r.addMesh(slab);
    const auto f = r.renderOne(Eigen::Isometry3d::Identity(),
                               {{0, pose(-0.07, 0.0, 0.55, 0.7), 1, 1}, {1, pose(0.06, 0.03, 0.5, 0.0), 2, 2},
                                {2, pose(0.0, 0.02, 0.75, 0.3), 3, 3}});
    // Edges may move by a pixel between drivers: allow a thin band of differing pixels.
    expectGolden(exporters::colorLabels(f.instance_ids), "instances.png", 0, 40, tag);
    expectGolden(depthImage(f.depth, 0.4f, 0.9f), "depth.png", 2, 40, tag);
  }
}

}  // namespace
}  // namespace vklabel
