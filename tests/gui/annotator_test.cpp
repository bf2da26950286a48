// The Annotator headless (offscreen views, lavapipe, validation on) on the synthetic alignment
// scene (tests/support/synth_scene.h): the confidence view of a map.ply, the scene mesh view.
#include <gtest/gtest.h>

#include "core/align/cloud.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/mesh_io.h"
#include "core/scene/scene.h"
#include "core/synth/synth.h"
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
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const fs::path dir = test::freshOutputDir("gui-confidence-scene");
  fs::copy(test::sharedAlignScene(models), dir, fs::copy_options::recursive);
  {
    gui::Annotator plain(ctx(), dir.string());
    EXPECT_FALSE(plain.document().hasConfidence());
    plain.views().setColorMode(gui::ColorMode::Confidence);
    EXPECT_EQ(plain.views().colorMode(), gui::ColorMode::Color);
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
  ASSERT_TRUE(a.document().hasConfidence());
  a.views().setColorMode(gui::ColorMode::Confidence);
  ASSERT_EQ(a.views().colorMode(), gui::ColorMode::Confidence);
  a.views().setMapCameraToFrame(0);
  a.renderViews();
  const gui::ViewRenderer& view = *a.views().mapView();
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

// scene.yaml's mesh (a box 0.5 m in front of the first camera) shown instead of the map: the
// view's centre hits the mesh draw after the placed objects, in its shaded grey; off, the map is
// back. A scene without a mesh refuses the view.
TEST_F(AnnotatorTest, SceneMeshIsShownInsteadOfTheMap) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const fs::path dir = test::freshOutputDir("gui-scene-mesh");
  fs::copy(test::sharedAlignScene(models), dir, fs::copy_options::recursive);
  {
    gui::Annotator plain(ctx(), dir.string());
    EXPECT_EQ(plain.document().sceneMesh(), nullptr);
    plain.views().setSceneMeshShown(true);
    EXPECT_FALSE(plain.views().sceneMeshShown());
    EXPECT_NE(plain.status().find("no mesh"), std::string::npos) << plain.status();
  }
  scene::Scene s = scene::loadScene(dir.string());
  const Eigen::Isometry3d T_world_camera = io::readTrajectory(s.path(s.files.trajectory)).poses[0].T_world_camera;
  Mesh box = synth::makeBox({0.3f, 0.3f, 0.3f});
  for (Eigen::Vector3f& p : box.positions) p = (T_world_camera * (p.cast<double>() + Eigen::Vector3d(0, 0, 0.5))).cast<float>();
  mesh::saveMesh((dir / "mesh.ply").string(), box);
  s.files.mesh = "mesh.ply";
  scene::saveScene(s);

  gui::Annotator a(ctx(), dir.string());
  ASSERT_NE(a.document().sceneMesh(), nullptr);
  a.views().setMapCameraToFrame(0);
  a.views().setSceneMeshShown(true);
  ASSERT_TRUE(a.views().sceneMeshShown());
  a.renderViews();
  const gui::ViewRenderer& view = *a.views().mapView();
  const int u = int(view.width()) / 2, v = int(view.height()) / 2;
  gui::Pick p = view.pick(u, v);
  ASSERT_TRUE(p.hit);
  EXPECT_EQ(p.mesh, int(a.document().objects().size()));  // after the placed objects
  EXPECT_NEAR((T_world_camera.inverse() * p.point).z(), 0.35, 0.01);  // the box's near face
  const ImageRgb8 img = view.readColor();
  EXPECT_NEAR(img.at(u, v, 0), img.at(u, v, 1), 6);  // grey, not the map's colours
  EXPECT_GT(img.at(u, v, 0), 60);
  a.views().setSceneMeshShown(false);
  a.renderViews();
  p = view.pick(u, v);
  EXPECT_TRUE(!p.hit || p.mesh != int(a.document().objects().size()));
}

}  // namespace
}  // namespace vklabel
