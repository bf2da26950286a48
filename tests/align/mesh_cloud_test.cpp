// A triangle mesh as the scene cloud of `vklabel align`: a PLY with faces is sampled, and
// `--cloud mesh` (or no map.ply) takes scene.yaml's mesh.
#include <gtest/gtest.h>

#include "core/align/cloud.h"
#include "core/mesh/mesh_io.h"
#include "core/scene/scene.h"
#include "core/synth/synth.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

Mesh colouredBox() {
  Mesh box = synth::makeBox({0.2f, 0.1f, 0.1f});
  box.colors.assign(box.positions.size(), Eigen::Vector3f(1.0f, 0.0f, 0.0f));
  return box;
}

TEST(MeshCloud, PlyWithFacesIsSampledWithFaceNormals) {
  const fs::path dir = test::freshOutputDir("align_mesh_cloud");
  mesh::saveMesh((dir / "mesh.ply").string(), colouredBox());
  const align::SceneCloud cloud = align::loadPlyCloud((dir / "mesh.ply").string(), std::nullopt, 0.005);
  const double area = 2 * (0.2 * 0.1 + 0.2 * 0.1 + 0.1 * 0.1);
  EXPECT_NEAR(double(cloud.size()), area / (0.005 * 0.005), 12.0);  // within a point per triangle
  ASSERT_EQ(cloud.colors.size(), cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    // Face normals of a centred box: axis-aligned and pointing away from the centre.
    EXPECT_NEAR(cloud.normals[i].cwiseAbs().maxCoeff(), 1.0f, 1e-5f);
    EXPECT_GT(cloud.normals[i].dot(cloud.positions[i]), 0.0f);
    EXPECT_TRUE(cloud.colors[i].isApprox(Eigen::Vector3f(1, 0, 0), 1e-5f));
  }
  EXPECT_THROW(align::loadPlyCloud((dir / "mesh.ply").string(), 5.0), Error);  // no confidences in a mesh
}

TEST(MeshCloud, SceneMeshIsTheCloudWithoutAMap) {
  const fs::path dir = test::freshOutputDir("align_scene_mesh_cloud");
  scene::Scene s;
  s.folder = dir.string();
  s.files.log = "log";
  align::SceneCloudOptions o;
  try {
    o.cloud_path = "mesh";
    align::loadSceneCloud(s, o);
    FAIL() << "--cloud mesh without a mesh must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no 'mesh' for --cloud mesh"), std::string::npos) << e.what();
  }
  s.files.mesh = "mesh.ply";
  scene::saveScene(s);
  s = scene::loadScene(dir.string());
  ASSERT_EQ(s.files.mesh, "mesh.ply");
  mesh::saveMesh((dir / "mesh.ply").string(), colouredBox());
  std::string source;
  for (const std::string& path : {std::string("mesh"), std::string()}) {
    o.cloud_path = path;
    const align::SceneCloud cloud = align::loadSceneCloud(s, o, &source);
    EXPECT_GT(cloud.size(), 1000u);
    EXPECT_NE(source.find("mesh.ply"), std::string::npos) << source;
  }
}

}  // namespace
}  // namespace vklabel
