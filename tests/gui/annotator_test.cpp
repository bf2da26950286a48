// The Annotator headless (offscreen views, lavapipe, validation on) on the synthetic alignment
// scene (tests/support/synth_scene.h): the confidence view of a map.ply.
#include <gtest/gtest.h>

#include "core/align/cloud.h"
#include "core/scene/scene.h"
#include "gui/annotator.h"
#include "tests/support/synth_scene.h"
#include "tests/support/gpu_fixture.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using AnnotatorTest = test::GpuTest;

// The scene's cloud written as map.ply with a confidence growing along world x; in
// the confidence view every map pixel has the ramp colour of the confidence where it was picked.
// Without map.ply (frames back-projected, no confidence) the view is refused.
TEST_F(AnnotatorTest, ConfidenceViewColoursTheMapByItsConfidence) {
  const fs::path models = test::dataPath("ycb-models");
  if (models.empty()) GTEST_SKIP() << "needs ../shared/data/ycb-models";
  const fs::path dir = test::freshOutputDir("gui-confidence-scene");
  fs::copy(test::sharedAlignScene(models), dir, fs::copy_options::recursive);
  {
    gui::Annotator plain(ctx(), dir.string());
    EXPECT_FALSE(plain.hasConfidence());
    plain.setColorMode(gui::ColorMode::Confidence);
    EXPECT_EQ(plain.colorMode(), gui::ColorMode::Color);
    EXPECT_NE(plain.status().find("no confidence"), std::string::npos) << plain.status();
  }

  const align::SceneCloud cloud = align::loadSceneCloud(scene::loadScene(dir.string()), {});
  double x0 = 1e9, x1 = -1e9, mean = 0;
  for (const auto& p : cloud.positions)
    x0 = std::min(x0, double(p.x())), x1 = std::max(x1, double(p.x())), mean += p.x();
  mean /= double(cloud.size());
  // 10 (stable) at the mean, 40 units of confidence across the scene.
  const auto confidence = [&](double x) { return float(std::max(0.0, 10.0 + 40.0 * (x - mean) / (x1 - x0))); };
  std::vector<float> conf;
  for (const auto& p : cloud.positions) conf.push_back(confidence(p.x()));
  align::writePlyCloud((dir / align::kMapFile).string(), cloud, &conf);

  gui::Annotator a(ctx(), dir.string());
  ASSERT_TRUE(a.hasConfidence());
  a.setColorMode(gui::ColorMode::Confidence);
  ASSERT_EQ(a.colorMode(), gui::ColorMode::Confidence);
  a.setMapCameraToFrame(0);
  a.renderViews();
  const gui::ViewRenderer& view = *a.mapView();
  const ImageRgb8 img = view.readColor();
  const float stable = a.options().stable_confidence;
  int compared = 0, stable_pixels = 0;
  for (int v = 20; v < int(view.height()); v += 37)
    for (int u = 20; u < int(view.width()); u += 37) {
      const gui::Pick p = view.pick(u, v);
      if (!p.hit || p.mesh >= 0) continue;
      // The pixel's surfel lies within its 2.5 mm radius of the pick point: 0.1 of confidence.
      const float c = confidence(p.point.x());
      if (std::abs(c - stable) < 0.5f) continue;
      const Eigen::Vector3f rgb = gui::confidenceColor(c, stable);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(img.at(u, v, k), rgb[k] * 255, 4.0) << u << "," << v << " confidence " << c;
      ++compared;
      stable_pixels += c >= stable;
    }
  std::printf("confidence view: %d pixels compared, %d stable\n", compared, stable_pixels);
  EXPECT_GT(compared, 100);
  EXPECT_GT(stable_pixels, 10);
  EXPECT_LT(stable_pixels, compared - 10);
}

}  // namespace
}  // namespace vklabel
