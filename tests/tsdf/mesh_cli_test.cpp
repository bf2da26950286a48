// `vklabel mesh` end to end on a tiny synthetic scene: the mesh file (binary PLY with faces and
// colours, or OBJ), its record in scene.yaml, the surface where the true depth is; and bad input
// named with the fix.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/io/image_io.h"
#include "core/io/ply.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/mesh_io.h"
#include "core/scene/scene.h"
#include "tests/support/test_support.h"

namespace fs = std::filesystem;
using namespace vklabel;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Generated once per test process, in a folder of the test's own (ctest runs the tests of this
// file as parallel processes): one object, 8 frames at 160x120.
const fs::path& tinyScene() {
  static const fs::path dir = [] {
    const fs::path models = test::dataPath("ycb-models");
    if (models.empty()) return fs::path();
    const fs::path d =
        test::freshOutputDir(std::string("mesh-cli-") + ::testing::UnitTest::GetInstance()->current_test_info()->name()) /
        "scene";
    std::string out;
    const int rc = test::runCommand(test::vklabelBinary() + " synth " + d.string() + " --models " + models.string() +
                                        " --objects 003_cracker_box --frames 8 --width 160 --height 120 --seed 3",
                                    &out);
    EXPECT_EQ(rc, 0) << out;
    return d;
  }();
  return dir;
}

std::string run(const std::string& args, int* rc) {
  std::string out;
  *rc = test::runCommand(test::vklabelBinary() + " mesh " + args, &out);
  return out;
}

}  // namespace

TEST(MeshCli, WritesAColouredPlyAndRecordsItInTheScene) {
  const fs::path& scene = tinyScene();
  if (scene.empty()) GTEST_SKIP() << test::missingDataReason("ycb-models");
  int rc = 0;
  const std::string out = run(scene.string() + " --voxel 0.01 --frames 0:8 --quiet", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_TRUE(contains(out, "from 8 frames")) << out;
  EXPECT_TRUE(contains(out, "memory: ")) << out;
  EXPECT_TRUE(contains(out, " blocks (")) << out;
  const io::PlyData ply = io::readPly((scene / "mesh.ply").string());
  ASSERT_GT(ply.triangles.size(), 1000u);
  EXPECT_EQ(ply.colors.size(), ply.positions.size());
  EXPECT_EQ(ply.normals.size(), ply.positions.size());
  EXPECT_EQ(scene::loadScene(scene.string()).files.mesh, "mesh.ply");
  // The mesh lies on the true surface: of the vertices on the table and object that frame 0
  // sees (nearer than 1.2 m, within 5 cm of its exact depth, from its true pose), nearly all are
  // within a voxel of it. (The room's walls, 2-3 m away, have a depth noise of about a voxel.)
  const ImageU16 gt = io::readPngU16((scene / "gt" / "000000-depth.png").string());
  ASSERT_EQ(gt.width, 160);
  const Eigen::Isometry3d T_camera_world =
      io::readTumTrajectory((scene / "trajectory.txt").string()).poses[0].T_world_camera.inverse();
  const double f = 525.0 * 160 / 640, cx = 79.5, cy = 59.5;
  size_t seen = 0, near = 0;
  for (const auto& p : ply.positions) {
    const Eigen::Vector3d c = T_camera_world * p.cast<double>();
    const int u = int(std::lround(f * c.x() / c.z() + cx)), v = int(std::lround(f * c.y() / c.z() + cy));
    if (c.z() <= 0 || c.z() > 1.2 || u < 0 || v < 0 || u >= 160 || v >= 120 || gt.at(u, v) == 0) continue;
    const double gap = std::abs(gt.at(u, v) / 5000.0 - c.z());
    seen += gap < 0.05;
    near += gap < 0.01;
  }
  ASSERT_GT(seen, 500u);
  EXPECT_GT(double(near), 0.95 * double(seen)) << near << " of " << seen;
}

TEST(MeshCli, WritesObjWithinBounds) {
  const fs::path& scene = tinyScene();
  if (scene.empty()) GTEST_SKIP() << test::missingDataReason("ycb-models");
  const fs::path obj = scene / "table.obj";
  int rc = 0;
  const std::string out =
      run(scene.string() + " --voxel 0.01 --bounds -0.5,-0.4,-0.05,0.5,0.4,0.3 -o " + obj.string() + " --quiet", &rc);
  ASSERT_EQ(rc, 0) << out;
  const Mesh m = mesh::loadMesh(obj.string());
  ASSERT_GT(m.triangles.size(), 500u);
  for (const auto& p : m.positions) {
    ASSERT_TRUE(p.x() >= -0.5f - 1e-5f && p.x() <= 0.5f + 1e-5f && p.z() >= -0.05f - 1e-5f && p.z() <= 0.3f + 1e-5f)
        << p.transpose();
  }
}

TEST(MeshCli, BadInputIsNamed) {
  const fs::path& scene = tinyScene();
  if (scene.empty()) GTEST_SKIP() << test::missingDataReason("ycb-models");
  int rc = 0;
  std::string out = run(scene.string() + " --voxel 0", &rc);
  EXPECT_NE(rc, 0);
  EXPECT_TRUE(contains(out, "--voxel 0: expected a voxel size")) << out;
  out = run(scene.string() + " --frames 5:100", &rc);
  EXPECT_NE(rc, 0);
  EXPECT_TRUE(contains(out, "--frames 5:100: outside the log")) << out;
  out = run(scene.string() + " -o " + (scene / "m.stl").string(), &rc);
  EXPECT_NE(rc, 0);
  EXPECT_TRUE(contains(out, "unknown mesh format '.stl' (write .ply or .obj)")) << out;
  out = run(scene.string() + " --bounds 1,2,3", &rc);
  EXPECT_NE(rc, 0);
  EXPECT_TRUE(contains(out, "--bounds '1,2,3': expected six numbers")) << out;
  out = run((scene / "nope").string(), &rc);
  EXPECT_NE(rc, 0);
  EXPECT_TRUE(contains(out, "not a scene folder")) << out;
  out = run(scene.string() + " --bounds 5,5,5,6,6,6", &rc);
  EXPECT_NE(rc, 0);
  EXPECT_TRUE(contains(out, "the volume holds no surface")) << out;
}

// `bench mesh --open3d --repeats`: vklabel and the peer take turns on the same frames, each run
// reported and the medians compared. The stand-in peer checks its command line, counts calls and
// writes a one-triangle mesh.
TEST(BenchMeshCli, RepeatsAlternateWithThePeerAndReportMedians) {
  const fs::path& scene = tinyScene();
  if (scene.empty()) GTEST_SKIP() << test::missingDataReason("ycb-models");
  const fs::path dir = test::freshOutputDir("bench_mesh_repeats");
  const fs::path stub = dir / "stub_peer.py", calls = dir / "calls.txt";
  {
    std::ofstream f(stub);
    f << "import os, sys\n"
         "folder, out = sys.argv[1], sys.argv[sys.argv.index('--out') + 1]\n"
         "assert sys.argv[sys.argv.index('--voxel') + 1] == '0.01'\n"
         "assert len(os.listdir(os.path.join(folder, 'depth'))) == 8\n"
         "n = len(open('" << calls.string() << "').readlines()) if os.path.exists('" << calls.string() << "') else 0\n"
         "open('" << calls.string() << "', 'a').write('call\\n')\n"
         "open(out, 'w').write('ply\\nformat ascii 1.0\\nelement vertex 3\\nproperty float x\\nproperty float y\\n"
         "property float z\\nelement face 1\\nproperty list uchar int vertex_indices\\nend_header\\n"
         "0 0 1\\n0.1 0 1\\n0 0.1 1\\n3 0 1 2\\n')\n"
         "print('open3d marching cubes: %.2f ms' % (10.0 * (n + 1)))\n"
         "print('open3d integration: %.3f ms/frame' % [1000.0, 3000.0, 2000.0][n])\n";
  }
  std::string out;
  const int rc = test::runCommand(test::vklabelBinary() + " bench mesh " + scene.string() +
                                      " --voxel 0.01 --repeats 3 --open3d python3 --open3d-script " + stub.string(),
                                  &out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_TRUE(contains(out, "run 1 of 3: integration vklabel")) << out;
  EXPECT_TRUE(contains(out, "open3d 1000.000 ms/frame")) << out;
  EXPECT_TRUE(contains(out, "run 3 of 3: integration vklabel")) << out;
  EXPECT_TRUE(contains(out, "open3d 2000.000 ms/frame")) << out;
  // The medians: 2000 ms per frame of integration, 20 ms of marching cubes.
  EXPECT_TRUE(contains(out, "open3d integration: 2000.000 ms/frame (0 frames/s); marching cubes 20.00 ms (median of the runs)"))
      << out;
  EXPECT_TRUE(contains(out, "3 run(s)")) << out;
  EXPECT_TRUE(contains(out, "open3d mesh vs true surface")) << out;
  std::ifstream in(calls);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  EXPECT_EQ(n, 3);
}
