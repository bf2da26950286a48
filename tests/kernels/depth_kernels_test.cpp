// CPU reference vs GPU parity for the depth kernels (bilateral filter, pyramid, vertex and
// normal maps), on random inputs. Float kernels agree to 1e-5 m (the GPU's exp/division differ
// from libm in the last bits).
#include <gtest/gtest.h>

#include <random>
#include <tuple>
#include <utility>

#include "core/kernels/depth_kernels.h"
#include "core/kernels/reference/depth_kernels_reference.h"
#include "tests/support/gpu_fixture.h"

namespace vklabel {
namespace {

using Kernels = test::GpuTest;

// Piecewise-smooth depth with steps, noise and holes: exercises the edge-aware paths.
ImageF32 randomDepth(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  ImageF32 d(w, h);
  const float a = 0.5f + uni(rng), b = uni(rng) * 0.01f, c = uni(rng) * 0.01f;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      float z = a + b * u + c * v;
      if (u > w / 2 && v < h / 2) z += 0.3f;  // a depth discontinuity
      d.at(u, v) = uni(rng) < 0.05f ? 0.0f : z + noise(rng);
    }
  return d;
}

Intrinsics smallCamera(int w, int h) {
  Intrinsics K;
  K.width = w;
  K.height = h;
  K.fx = 60.0;
  K.fy = 58.0;
  K.cx = (w - 1) / 2.0 + 0.3;
  K.cy = (h - 1) / 2.0 - 0.2;
  return K;
}

void expectImagesNear(const std::vector<float>& gpu, const ImageF32& cpu, float tol, const char* what) {
  ASSERT_EQ(gpu.size(), cpu.data.size()) << what;
  size_t bad = 0;
  for (size_t i = 0; i < gpu.size(); ++i)
    if (!(std::abs(gpu[i] - cpu.data[i]) <= tol)) {
      if (bad++ < 5) ADD_FAILURE() << what << " pixel " << i << ": gpu " << gpu[i] << " cpu " << cpu.data[i];
    }
  EXPECT_EQ(bad, 0u) << what;
}

TEST_F(Kernels, BilateralFilterMatchesReference) {
  // The radius and the tap lattice specialise the shader: the default (6) and others, odd too.
  for (auto [seed, radius, lattice] : {std::tuple{1u, 6, 2u}, std::tuple{2u, 6, 1u}, std::tuple{3u, 2, 2u},
                                       std::tuple{4u, 3, 2u}, std::tuple{5u, 3, 1u}, std::tuple{7u, 6, 4u},
                                       std::tuple{8u, 3, 4u}}) {
    const int w = 67, h = 45;  // not multiples of the 16x16 tile (or of a CPU device's run of 16)
    const ImageF32 depth = randomDepth(w, h, seed);
    kernels::BilateralConfig cfg;
    cfg.radius = radius;
    cfg.lattice = lattice;
    cfg.depth_max_m = 1.2f;  // part of the image is beyond the cutoff
    kernels::BilateralFilter filter(ctx(), cfg);
    gpu::Buffer<float> in(ctx(), depth.pixels()), out(ctx(), depth.pixels());
    in.upload(depth.data);
    ctx().submitAndWait([&](VkCommandBuffer cmd) { filter.record(cmd, in, out, w, h); });
    expectImagesNear(out.download(), kernels::bilateralFilterReference(depth, cfg), 1e-5f, "bilateral");
  }
  // Each lattice is a different filter, but not far from the whole window.
  const ImageF32 depth = randomDepth(67, 45, 6);
  kernels::BilateralConfig full;
  full.lattice = 1;
  const ImageF32 b = kernels::bilateralFilterReference(depth, full);
  for (uint32_t lattice : {2u, 4u}) {
    kernels::BilateralConfig sparse;
    sparse.lattice = lattice;
    const ImageF32 a = kernels::bilateralFilterReference(depth, sparse);
    size_t differ = 0, far = 0;
    for (size_t i = 0; i < a.data.size(); ++i) {
      differ += a.data[i] != b.data[i];
      far += std::abs(a.data[i] - b.data[i]) > 0.01f;
    }
    EXPECT_GT(differ, a.data.size() / 2) << "lattice " << lattice;
    EXPECT_LT(far, a.data.size() / 100) << "lattice " << lattice;
  }
  kernels::BilateralConfig bad_lattice;
  bad_lattice.lattice = 3;
  EXPECT_THROW(kernels::BilateralFilter(ctx(), bad_lattice), std::exception);
  kernels::BilateralConfig too_wide;
  too_wide.radius = 16;
  EXPECT_THROW(kernels::BilateralFilter(ctx(), too_wide), std::exception);
}

TEST_F(Kernels, BilateralFilterSmoothsNoiseButKeepsEdges) {
  // Invariant beyond parity: a noisy step keeps its height and loses most of its noise.
  const int w = 64, h = 32;
  std::mt19937 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.005f);
  ImageF32 depth(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) depth.at(u, v) = (u < w / 2 ? 1.0f : 1.5f) + noise(rng);
  const ImageF32 f = kernels::bilateralFilterReference(depth);
  double err_in = 0, err_out = 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const float truth = u < w / 2 ? 1.0f : 1.5f;
      err_in += std::pow(depth.at(u, v) - truth, 2);
      err_out += std::pow(f.at(u, v) - truth, 2);
    }
  EXPECT_LT(err_out, 0.2 * err_in);
  EXPECT_NEAR(f.at(w / 2 - 1, h / 2), 1.0f, 0.01f);
  EXPECT_NEAR(f.at(w / 2, h / 2), 1.5f, 0.01f);
}

TEST_F(Kernels, ThreeLevelPyramidMatchesReference) {
  for (auto kind : {kernels::PyramidKind::Depth, kernels::PyramidKind::Intensity}) {
    const ImageF32 depth = randomDepth(83, 61, 9);
    kernels::PyramidDown down(ctx(), kind);
    kernels::PyramidBuffers pyr(ctx(), depth.width, depth.height);
    pyr.level[0].upload(depth.data);
    ctx().submitAndWait([&](VkCommandBuffer cmd) { kernels::recordPyramid(cmd, down, pyr); });
    ImageF32 ref = depth;
    for (int l = 1; l < kernels::kPyramidLevels; ++l) {
      ref = kernels::pyramidDownReference(ref, kind);
      ASSERT_EQ(ref.width, pyr.width[l]);
      ASSERT_EQ(ref.height, pyr.height[l]);
      // Compare each level against the reference computed from the GPU's previous level input
      // chain: both chains start from the same level 0, so errors can only grow by float noise.
      expectImagesNear(pyr.level[l].download(size_t(pyr.width[l]) * pyr.height[l]), ref, 2e-5f,
                       kind == kernels::PyramidKind::Depth ? "depth pyramid" : "intensity pyramid");
    }
  }
}

TEST_F(Kernels, VertexNormalMapsMatchReference) {
  const int w = 50, h = 37;
  const ImageF32 depth = randomDepth(w, h, 4);
  const Intrinsics K = smallCamera(w, h);
  kernels::VertexNormalMap vn(ctx());
  gpu::Buffer<float> d(ctx(), depth.pixels());
  gpu::Buffer<Eigen::Vector4f> vb(ctx(), depth.pixels()), nb(ctx(), depth.pixels());
  d.upload(depth.data);
  ctx().submitAndWait([&](VkCommandBuffer cmd) { vn.record(cmd, d, K, vb, nb); });
  std::vector<Eigen::Vector4f> vref, nref;
  kernels::vertexNormalReference(depth, K, vref, nref);
  const auto vg = vb.download(), ng = nb.download();
  size_t valid_normals = 0;
  for (size_t i = 0; i < vref.size(); ++i) {
    ASSERT_EQ(vg[i].w(), vref[i].w()) << "vertex validity at " << i;
    ASSERT_EQ(ng[i].w(), nref[i].w()) << "normal validity at " << i;
    EXPECT_LT((vg[i] - vref[i]).norm(), 1e-5f) << "vertex " << i;
    if (nref[i].w() > 0) {
      ++valid_normals;
      EXPECT_GT(ng[i].head<3>().dot(nref[i].head<3>()), 1.0f - 1e-4f) << "normal " << i;
      EXPECT_LT(ng[i].head<3>().dot(vref[i].head<3>()), 0.0f) << "normal faces the camera";
    }
  }
  EXPECT_GT(valid_normals, vref.size() / 2);
}

}  // namespace
}  // namespace vklabel
