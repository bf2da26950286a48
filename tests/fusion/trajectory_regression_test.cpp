// The engine's frame in few round trips (preprocessing with tracking, then fusion, cleanup and
// the prediction in one or two submissions: FusionConfig::frame_submissions 2 or 3) against
// main's engine before that change (a submission and a wait per stage and upload): on real
// frames the trajectory and the map size must not move.
// The fixture (tests/fusion/data/redkitchen_main_trajectories.txt) says how it was made.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "core/fusion/fuse_job.h"
#include "core/fusion/fusion_engine.h"
#include "core/io/frame_source.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

struct Reference {
  uint32_t surfels = 0;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
};

// Per image width, the reference frames in order.
std::map<int, std::vector<Reference>> readReference() {
  const std::string path = std::string(VKLABEL_FUSION_FIXTURES) + "/redkitchen_main_trajectories.txt";
  std::ifstream in(path);
  EXPECT_TRUE(in) << path << ": cannot open";
  std::map<int, std::vector<Reference>> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    int width = 0, frame = 0;
    Reference r;
    double t[3], q[4];
    s >> width >> frame >> r.surfels >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3];
    EXPECT_TRUE(s) << path << ": bad line '" << line << "'";
    EXPECT_EQ(size_t(frame), out[width].size()) << path << ": frames out of order";
    r.T_world_camera.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
    r.T_world_camera.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    out[width].push_back(r);
  }
  return out;
}

using TrajectoryRegression = test::GpuTest;

TEST_F(TrajectoryRegression, FewerRoundTripsKeepMainsTrajectoryAndMap) {
  VKLABEL_REQUIRE_DATA(dir, "7scenes-redkitchen-seq01");
  const auto reference = readReference();
  ASSERT_EQ(reference.size(), 2u);
  auto log = io::openLog(dir.string());
  struct Case {
    int downsample;
    uint32_t active_window, unstable_window;  // short, so that loop checks run within the frames
    uint32_t submissions;                     // FusionConfig::frame_submissions: both ways
  };
  for (const Case c : {Case{1, 6, 3, 3}, Case{2, 10, 5, 2}}) {
    const Intrinsics K = fusion::fusedIntrinsics(*log, c.downsample);
    const std::vector<Reference>& ref = reference.at(K.width);
    fusion::FusionConfig config;
    config.active_window = c.active_window;
    config.unstable_window = c.unstable_window;
    config.frame_submissions = c.submissions;
    fusion::FusionEngine engine(ctx(), K, config);
    const auto downsample = fusion::downsampler(c.downsample);
    double worst_m = 0, worst_deg = 0;
    for (size_t k = 0; k < ref.size(); ++k) {
      Frame f = log->read(k);
      if (downsample) f = downsample(std::move(f));
      const gpu::Context::SubmitCounts before = ctx().submitCounts();
      const fusion::FrameResult r = engine.processFrame(f);
      const gpu::Context::SubmitCounts after = ctx().submitCounts();
      ASSERT_NE(r.status, fusion::TrackingStatus::Lost) << K.width << "x" << K.height << " frame " << k;
      EXPECT_EQ(r.surfels, ref[k].surfels) << K.width << "x" << K.height << " frame " << k << ": map size";
      const Eigen::Isometry3d d = ref[k].T_world_camera.inverse() * r.T_world_camera;
      worst_m = std::max(worst_m, d.translation().norm());
      worst_deg = std::max(worst_deg, Eigen::AngleAxisd(d.linear()).angle() * 180.0 / 3.14159265358979);
      // frame_submissions submissions, each waited for once; a local loop check that ends on the
      // coverage bound adds none (the checks here do: the short windows leave no inactive
      // surfels in view), a global attempt one (the inactive splat at the keyframe with its
      // pixel count).
      const bool global = r.loop.rejected.find("global") != std::string::npos;
      EXPECT_EQ(after.submits - before.submits, c.submissions + (global ? 1u : 0u)) << K.width << " frame " << k;
      EXPECT_EQ(after.waits - before.waits, after.submits - before.submits) << K.width << " frame " << k;
    }
    EXPECT_LE(worst_m, 1e-4) << K.width << "x" << K.height << ": the trajectory moved (max over frames)";
    EXPECT_LE(worst_deg, 0.01) << K.width << "x" << K.height;
    std::printf("%dx%d, %zu frames, %u submissions: largest pose difference to main %.3g mm, %.3g deg\n", K.width,
                K.height, ref.size(), c.submissions, 1e3 * worst_m, worst_deg);
  }
}

}  // namespace
}  // namespace vklabel
