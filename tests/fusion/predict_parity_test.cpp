// The model-prediction kernels (and the surfel encodings) against their CPU references
// (core/fusion/reference/fusion_reference.h). Each kernel is fed the GPU's own inputs (the
// previous kernel's GPU output), so a difference points at one kernel; tolerances cover float
// rounding (GPU vs CPU float, half-float and snorm16 quantisation), never different rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tests/fusion/parity_rig.h"

namespace vklabel {
namespace {

using namespace parity_test;

// ---- encodings ----

TEST_F(KernelParityTest, EncodingsRoundTrip) {
  for (const Eigen::Vector3f& n : {Eigen::Vector3f(0, 0, 1), Eigen::Vector3f(0, 0, -1), Eigen::Vector3f(1, -2, 0.5),
                                  Eigen::Vector3f(-0.3f, 0.2f, -1), Eigen::Vector3f(1, 1, 0)}) {
    EXPECT_LT((fusion::decodeNormal(fusion::encodeNormal(n)) - n.normalized()).norm(), 1e-4f) << n.transpose();
  }
  const Eigen::Vector2f cr = fusion::unpackHalf2(fusion::packHalf2(7.3f, 0.0042f));
  EXPECT_NEAR(cr.x(), 7.3f, 7.3f / 1024);
  EXPECT_NEAR(cr.y(), 0.0042f, 0.0042f / 1024);
  EXPECT_FLOAT_EQ(fusion::luma(0xffffff), 1.0f);
}

// ---- model prediction ----

// A map fused from one frame at `time`, predicted at a moved pose: every kernel of
// ModelPredictor::run against its reference.
TEST_F(KernelParityTest, PredictionKernelsMatchOnAFusedMap) {
  Scene scene(ctx());
  FusionConfig config;
  config.capacity = 40000;
  Rig rig(ctx(), config);
  rig.fuse(scene.frame(Eigen::Isometry3d::Identity(), 0), Eigen::Isometry3d::Identity(), 0);
  const std::vector<Surfel> surfels = download(rig.surfels.map(), rig.surfels.count);
  ASSERT_GT(surfels.size(), 10000u);

  const Eigen::Isometry3d T = pose(0.05, -0.02, 0.03, 4.0);
  const fusion::PredictView view = predictView(config, T, 1, 0.0f);
  fusion::ModelPrediction pred(ctx(), camera());
  rig.predictor.run(rig.surfels, T, 1, 0.0f, pred);
  const size_t npix = size_t(camera().width) * camera().height;

  // The splat's keys: coverage, the depth bin of the nearest disc, and the winner, decoded by the
  // gather into surfel indices.
  const std::vector<uint64_t> keys_cpu = fusion::splatKeysReference(surfels, view);
  const std::vector<uint64_t> keys_gpu = pred.splat_key.download();
  const uint32_t drop = fusion::splatDepthDropBits(config.splat_depth_tolerance);
  ASSERT_EQ(drop, 10u) << "the default tolerance 1e-4 is a bin of 2^-13";
  const std::vector<uint32_t> index_gpu = pred.index_map.download();
  size_t covered = 0, coverage_differs = 0, depth_differs = 0, index_differs = 0;
  for (size_t i = 0; i < npix; ++i) {
    const bool g = keys_gpu[i] != ~uint64_t(0), c = keys_cpu[i] != ~uint64_t(0);
    covered += c;
    coverage_differs += g != c;
    // Ray depths at a bin's edge may round into the next bin.
    if (g && c) depth_differs += std::abs(int64_t(keys_gpu[i] >> 32) - int64_t(keys_cpu[i] >> 32)) > 1;
    const uint32_t id = c ? uint32_t(keys_cpu[i]) & ((1u << VKL_SPLAT_INDEX_BITS) - 1u) : kEmpty;
    index_differs += id != index_gpu[i];
  }
  EXPECT_GT(covered, npix * 8 / 10);
  EXPECT_LE(coverage_differs, 3u) << "pixels at a disc's rim";
  EXPECT_EQ(depth_differs, 0u);
  EXPECT_LE(index_differs, 3u + npix / 1000) << "depth bins or centre-distance steps decided differently";
  // Fusion's index-only prediction gives the same index map.
  fusion::ModelPrediction index_only(ctx(), camera());
  rig.predictor.run(rig.surfels, T, 1, 0.0f, index_only, fusion::ModelPredictor::Filter::Active,
                    fusion::ModelPredictor::Maps::IndexOnly);
  EXPECT_EQ(countDifferent(index_only.index_map.download(), index_gpu), 0u);
  // ... and completing it gives the same maps as the whole prediction.
  rig.predictor.completeMaps(rig.surfels, index_only);
  EXPECT_EQ(countDifferent(index_only.index_map.download(), index_gpu), 0u);
  EXPECT_EQ(countDifferent(index_only.color.download(), pred.color.download()), 0u);
  for (int l = 0; l < kernels::kPyramidLevels; ++l) {
    EXPECT_TRUE(index_only.vertex[l].download() == pred.vertex[l].download()) << "level " << l;
    EXPECT_TRUE(index_only.normal[l].download() == pred.normal[l].download()) << "level " << l;
    EXPECT_TRUE(index_only.intensity[l].download() == pred.intensity[l].download()) << "level " << l;
  }

  // Gather on the GPU's index map (surfel indices are keys with distance 0).
  const fusion::PredictedMaps maps = fusion::predictGatherReference(surfels, index_gpu, view);
  const auto vertex = pred.vertex[0].download(), normal = pred.normal[0].download();
  const auto color = pred.color.download();
  const auto intensity = pred.intensity[0].download();
  size_t vertex_differs = 0, normal_differs = 0, intensity_differs = 0;
  for (size_t i = 0; i < npix; ++i) {
    // The ray-plane intersection loses precision on grazing discs: relative to depth.
    vertex_differs += (vertex[i] - maps.vertex[i]).norm() > 1e-5f * (1.0f + std::abs(maps.vertex[i].z()));
    normal_differs += (normal[i] - maps.normal[i]).norm() > 1e-6f;
    intensity_differs += std::abs(intensity[i] - maps.intensity[i]) > 1e-6f;
  }
  EXPECT_LE(vertex_differs, npix / 1000);
  EXPECT_EQ(normal_differs, 0u);
  EXPECT_EQ(intensity_differs, 0u);
  EXPECT_EQ(countDifferent(color, maps.color), 0u);

  // Pyramid levels: map_subsample copies pixel (2x, 2y) of the level above.
  int w = camera().width, h = camera().height;
  for (int l = 1; l < kernels::kPyramidLevels; ++l) {
    std::vector<Eigen::Vector4f> v_cpu, n_cpu;
    fusion::mapSubsampleReference(pred.vertex[l - 1].download(), pred.normal[l - 1].download(), w, h, v_cpu, n_cpu);
    EXPECT_TRUE(pred.vertex[l].download() == v_cpu) << "level " << l;
    EXPECT_TRUE(pred.normal[l].download() == n_cpu) << "level " << l;
    w /= 2, h /= 2;
  }
}

// Hand-built surfels: a fronto-parallel grid of overlapping discs, one per pixel centre,
// created in reverse order (so the lowest index is the down-right neighbour), a layer 10 cm
// behind, and surfels that must not be predicted.
TEST_F(KernelParityTest, SplatKeysPickTheCentredSurfelAndSkipUnpredictedOnes) {
  const Intrinsics K = camera();
  FusionConfig config;
  config.capacity = 4000;
  const uint32_t time = 500;
  std::vector<Surfel> surfels;
  auto add = [&](const Eigen::Vector3f& p, float conf, uint32_t last_seen) {
    SurfelValues s;
    s.position = p;
    s.normal = Eigen::Vector3f(0, 0, -1);
    s.confidence = conf;
    s.radius = 2.5f * p.z() / float(K.fx);  // overlapping discs (capped at max_splat_px)
    s.color = 0x204080u + uint32_t(surfels.size());
    s.init_time = 0;
    s.last_seen = last_seen;
    surfels.push_back(fusion::encodeSurfel(s));
  };
  auto at = [&](int u, int v, float z) {
    return Eigen::Vector3f(float((u - K.cx) / K.fx) * z, float((v - K.cy) / K.fy) * z, z);
  };
  for (int v = 20; v < 40; ++v)
    for (int u = 30; u < 60; ++u) add(at(u, v, 1.1f), 20.0f, time);  // behind: loses everywhere
  const uint32_t grid_first = uint32_t(surfels.size());
  for (int v = 39; v >= 20; --v)
    for (int u = 59; u >= 30; --u) add(at(u, v, 1.0f), 20.0f, time);
  const uint32_t grid_end = uint32_t(surfels.size());
  add(at(100, 80, 1.0f), 1.0f, time);                        // below min_conf
  add(at(110, 80, 1.0f), 20.0f, time - config.active_window - 1);  // inactive
  add(Eigen::Vector3f(0.1f, 0.0f, -1.0f), 20.0f, time);       // behind the camera
  add(at(-20, 60, 1.0f), 20.0f, time);                        // outside the view
  ASSERT_LE(surfels.size(), config.capacity);

  fusion::SurfelStore store(ctx(), config.capacity);
  upload(store, surfels);
  fusion::ModelPredictor predictor(ctx(), config, K);
  fusion::ModelPrediction pred(ctx(), K);
  predictor.run(store, Eigen::Isometry3d::Identity(), time, 2.0f, pred);
  const auto index_gpu = pred.index_map.download();

  const fusion::PredictView view = predictView(config, Eigen::Isometry3d::Identity(), time, 2.0f);
  std::vector<uint32_t> keys;
  for (uint64_t k : fusion::splatKeysReference(surfels, view)) keys.push_back(uint32_t(k));
  const fusion::PredictedMaps maps = fusion::predictGatherReference(surfels, keys, view);
  EXPECT_LE(countDifferent(index_gpu, maps.index), 4u) << "only rim pixels may round differently";
  size_t not_centred = 0;
  for (int v = 20; v < 40; ++v)
    for (int u = 30; u < 60; ++u)
      not_centred += index_gpu[size_t(v) * K.width + u] != grid_first + uint32_t((39 - v) * 30 + (59 - u));
  EXPECT_EQ(not_centred, 0u) << "grid pixels whose surfel is not the one centred on them";
  size_t predicted = 0;
  for (size_t i = 0; i < index_gpu.size(); ++i) {
    if (index_gpu[i] == kEmpty) continue;
    ++predicted;
    EXPECT_TRUE(index_gpu[i] >= grid_first && index_gpu[i] < grid_end) << "pixel " << i << ": " << index_gpu[i];
  }
  EXPECT_GT(predicted, 30u * 20u);
  // Empty pixels: zero maps and intensity -1.
  const auto intensity = pred.intensity[0].download();
  const auto vertex = pred.vertex[0].download();
  EXPECT_EQ(intensity[0], -1.0f);
  EXPECT_EQ(vertex[0], Eigen::Vector4f::Zero());
}

TEST(InactiveCoverage, BoundCountsThePixelsNearMarkedCells) {
  const int w = 40, h = 24;  // 10 x 6 cells of 4 px
  const uint32_t cx = 10, cy = 6;
  std::vector<uint32_t> bits(2, 0u);
  auto mark = [&](uint32_t x, uint32_t y) { bits[(y * cx + x) >> 5] |= 1u << ((y * cx + x) & 31u); };
  EXPECT_EQ(fusion::coverageBound(bits, cx, cy, w, h, 2), 0.0);
  mark(4, 3);  // inside: the cell and 2 px around it
  EXPECT_DOUBLE_EQ(fusion::coverageBound(bits, cx, cy, w, h, 2), 8.0 * 8.0 / (w * h));
  mark(0, 0);  // a corner: the image clips the border
  EXPECT_DOUBLE_EQ(fusion::coverageBound(bits, cx, cy, w, h, 2), (64.0 + 36.0) / (w * h));
  EXPECT_DOUBLE_EQ(fusion::coverageBound(bits, cx, cy, w, h, 0), (16.0 + 16.0) / (w * h));
  std::fill(bits.begin(), bits.end(), ~0u);
  EXPECT_DOUBLE_EQ(fusion::coverageBound(bits, cx, cy, w, h, 2), 1.0);
}

// Fusion's splat marks where inactive surfels project; the bound it gives must hold the share
// of the image an inactive prediction at the same pose covers (loop closure rejects checks on
// it), and be close to it for a compact patch. Marking leaves the active index map as it was.
TEST_F(KernelParityTest, InactiveCoverageBoundsTheInactivePrediction) {
  const Intrinsics K = camera();
  FusionConfig config;
  config.capacity = 20000;
  const uint32_t time = 500, old = time - config.active_window - 1;
  const float min_conf = config.prediction_min_confidence;
  std::vector<Surfel> surfels;
  auto add = [&](int u, int v, float z, float conf, uint32_t last_seen) {
    SurfelValues s;
    s.position = {float((u - K.cx) / K.fx) * z, float((v - K.cy) / K.fy) * z, z};
    s.normal = Eigen::Vector3f(0, 0, -1);
    s.confidence = conf;
    s.radius = 1.5f * z / float(K.fx);
    s.color = 0x808080u;
    s.init_time = 0;
    s.last_seen = last_seen;
    surfels.push_back(fusion::encodeSurfel(s));
  };
  for (int v = 20; v < 60; ++v)
    for (int u = 30; u < 90; ++u) add(u, v, 1.0f, 20.0f, old);  // the inactive patch
  for (int v = 70; v < 110; v += 2)
    for (int u = 10; u < 150; u += 2) {
      add(u, v, 1.2f, 20.0f, time);      // active: not marked
      add(u + 1, v, 1.3f, 1.0f, old);    // inactive below the confidence: not marked
    }
  add(-6, 50, 1.0f, 20.0f, old);   // centre 6 px left of the image: its splat misses it
  ASSERT_LE(surfels.size(), config.capacity);
  fusion::SurfelStore store(ctx(), config.capacity);
  upload(store, surfels);
  fusion::ModelPredictor predictor(ctx(), config, K);
  fusion::ModelPrediction plain(ctx(), K), marked(ctx(), K), inactive(ctx(), K);
  using F = fusion::ModelPredictor::Filter;
  using M = fusion::ModelPredictor::Maps;
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  predictor.run(store, T, time, 0.0f, plain, F::Active, M::IndexOnly);
  predictor.run(store, T, time, 0.0f, marked, F::Active, M::IndexOnly, min_conf);
  EXPECT_EQ(countDifferent(plain.index_map.download(), marked.index_map.download()), 0u);
  const double bound = predictor.inactiveCoverageBound(T);
  predictor.run(store, T, time, min_conf, inactive, F::Inactive, M::IndexOnly);
  size_t covered = 0;
  for (uint32_t id : inactive.index_map.download()) covered += id != kEmpty;
  const double share = double(covered) / (double(K.width) * K.height);
  EXPECT_GT(share, 0.12);  // the 60 x 40 patch of 160 x 120
  EXPECT_GE(bound, share);
  EXPECT_LE(bound, share + 0.05);
  EXPECT_THROW(predictor.inactiveCoverageBound(pose(0.1, 0, 0, 0)), std::exception) << "marked at another pose";
  // Out of view at another pose: nothing marked.
  const Eigen::Isometry3d away = pose(0, 0, 0, 180);
  predictor.run(store, away, time, 0.0f, marked, F::Active, M::IndexOnly, min_conf);
  EXPECT_EQ(predictor.inactiveCoverageBound(away), 0.0);
  EXPECT_THROW(predictor.run(store, T, time, 0.0f, marked, F::All, M::IndexOnly, min_conf), std::exception);
}

TEST_F(KernelParityTest, EmptyMapPredictsNothing) {
  FusionConfig config;
  config.capacity = 16;
  fusion::SurfelStore store(ctx(), config.capacity);
  fusion::ModelPredictor predictor(ctx(), config, camera());
  fusion::ModelPrediction pred(ctx(), camera());
  predictor.run(store, Eigen::Isometry3d::Identity(), 0, 0.0f, pred);
  std::vector<uint32_t> keys;
  for (uint64_t k : pred.splat_key.download()) keys.push_back(uint32_t(k));
  const fusion::PredictedMaps maps =
      fusion::predictGatherReference({}, keys, predictView(config, Eigen::Isometry3d::Identity(), 0, 0));
  EXPECT_EQ(countDifferent(pred.index_map.download(), maps.index), 0u);
  EXPECT_TRUE(pred.intensity[0].download() == maps.intensity);
  EXPECT_TRUE(pred.normal[0].download() == maps.normal);
}

TEST_F(KernelParityTest, IntensityMatchesLuma) {
  Scene scene(ctx());
  FusionConfig config;
  fusion::Preprocessor preprocessor(ctx(), config);
  fusion::PreprocessedFrame frame(ctx(), camera());
  preprocessor.run(scene.frame(Eigen::Isometry3d::Identity(), 0), frame);
  ASSERT_TRUE(frame.has_color);
  const auto cpu = fusion::intensityReference(frame.color.download());
  const auto gpu = frame.intensity.level[0].download();
  ASSERT_EQ(cpu.size(), gpu.size());
  float max_diff = 0, max_value = 0;
  for (size_t i = 0; i < cpu.size(); ++i) {
    max_diff = std::max(max_diff, std::abs(cpu[i] - gpu[i]));
    max_value = std::max(max_value, cpu[i]);
  }
  EXPECT_LT(max_diff, 1e-6f);
  EXPECT_GT(max_value, 0.2f) << "a textured, lit frame";
}


// The refreshed tracking prediction (ModelPredictor::refresh) against a second splat of the
// fused map at the same pose, as ElasticFusion renders it: the same surfaces where both predict,
// nearly the same coverage.
TEST_F(KernelParityTest, RefreshedPredictionAgreesWithASecondSplat) {
  Scene scene(ctx());
  FusionConfig config;
  config.capacity = 80000;
  Rig rig(ctx(), config);
  const Eigen::Isometry3d poses[] = {Eigen::Isometry3d::Identity(), pose(0.03, 0.0, 0.01, 2.0),
                                     pose(0.06, 0.01, 0.02, 4.0), pose(0.08, 0.01, 0.03, 6.0)};
  fusion::ModelPrediction splat(ctx(), camera());
  for (uint32_t t = 0; t < 4; ++t) {
    const uint32_t first_new = rig.surfels.count;
    rig.fuse(scene.frame(poses[t], int(t)), poses[t], t);
    for (const float min_conf : {0.0f, 1.0f}) {
      if (t == 0 && min_conf > 0.0f) continue;  // one frame's weights stay below 1
      rig.refresh(first_new, min_conf);
      rig.predictor.run(rig.surfels, poses[t], t, min_conf, splat);
      const auto ids_r = rig.prediction.index_map.download(), ids_s = splat.index_map.download();
      const auto v_r = rig.prediction.vertex[0].download(), v_s = splat.vertex[0].download();
      size_t by_splat = 0, by_both = 0, close = 0;
      for (size_t i = 0; i < ids_r.size(); ++i) {
        by_splat += ids_s[i] != kEmpty;
        if (ids_s[i] == kEmpty || ids_r[i] == kEmpty) continue;
        ++by_both;
        close += (v_r[i] - v_s[i]).norm() < 0.005f;
      }
      // Measured: both predict at 98.5-98.7 % of the splat's pixels at min_conf 0, 93-94 % at 1
      // (young coplanar winners hide confident discs); 96.8-99.2 % of them within 5 mm (the least
      // on frame 0, where every surfel is new and a splat's discs reach past depth edges).
      const std::string at = "frame " + std::to_string(t) + ", min_conf " + std::to_string(min_conf);
      EXPECT_GE(double(by_both), (min_conf > 0.0f ? 0.9 : 0.97) * double(by_splat)) << at;
      EXPECT_GE(double(close), 0.95 * double(by_both)) << at;
      EXPECT_GT(by_splat, ids_s.size() / 2) << at;
    }
  }
}

}  // namespace
}  // namespace vklabel
