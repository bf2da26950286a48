// The prediction and fusion kernels against their CPU references (core/fusion/fusion_reference.h).
// Each kernel is fed the GPU's own inputs (the previous kernel's GPU output), so a difference
// points at one kernel; tolerances cover float rounding (GPU vs CPU float, half-float and
// snorm16 quantisation), never different rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/fusion/fusion_reference.h"
#include "core/fusion/stages.h"
#include "core/kernels/reference/depth_kernels_reference.h"
#include "core/render/shaded_renderer.h"
#include "core/synth/synth.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"
#include "tests/support/raycast.h"

namespace vklabel {
namespace {

using KernelParityTest = test::GpuTest;
using fusion::FusionConfig;
using fusion::Surfel;
using fusion::SurfelValues;
constexpr uint32_t kEmpty = VKL_EMPTY_KEY;

Intrinsics camera() { return test::centredCamera(160, 120, 140); }

Eigen::Isometry3d pose(double tx, double ty, double tz, double ry_deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(ry_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() << tx, ty, tz;
  return T;
}

// A textured room with a box and a sphere (slanted, curved and occluding surfaces).
struct Scene {
  Mesh room = synth::makeTexturedBox({3.0f, 2.5f, 4.0f}, synth::tileTexture(64, 1), 0.5f, true);
  Mesh box = test::makeBox({0.3f, 0.2f, 0.25f});
  Mesh sphere = test::makeSphere(0.15f, 24, 48);
  render::ShadedRenderer renderer;
  std::vector<render::ShadedItem> items;

  explicit Scene(const gpu::Context& ctx) : renderer(ctx, camera()) {
    Eigen::Isometry3d Tb = Eigen::Isometry3d::Identity(), Ts = Tb;
    Tb.translation() << 0.3, 0.2, 1.6;
    Tb.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
    Ts.translation() << -0.35, -0.1, 1.4;
    items = {{renderer.addMesh(room), Eigen::Isometry3d::Identity(), 0},
             {renderer.addMesh(box), Tb, 1},
             {renderer.addMesh(sphere), Ts, 2}};
  }
  Frame frame(const Eigen::Isometry3d& T_world_camera, int index) {
    const auto f = renderer.render(T_world_camera, items);
    Frame out;
    out.index = index;
    out.depth = f.depth;
    out.color = f.rgb;
    out.intrinsics = camera();
    return out;
  }
};

std::vector<Surfel> download(const gpu::RawBuffer& buffer, uint32_t count) {
  std::vector<Surfel> out(count);
  if (count) buffer.downloadBytes(out.data(), count * sizeof(Surfel));
  return out;
}

void upload(fusion::SurfelStore& store, const std::vector<Surfel>& surfels) {
  if (!surfels.empty()) store.buffers[store.current].uploadBytes(surfels.data(), surfels.size() * sizeof(Surfel));
  store.count = uint32_t(surfels.size());
}

// The fusion stages on one store, as FusionEngine runs them.
struct Rig {
  FusionConfig config;
  fusion::SurfelStore surfels;
  fusion::Preprocessor preprocessor;
  fusion::ModelPredictor predictor;
  fusion::Fuser fuser;
  fusion::PreprocessedFrame frame;
  fusion::ModelPrediction index, prediction;  // fusion's index map; the tracking prediction refreshed from it

  Rig(const gpu::Context& ctx, const FusionConfig& c)
      : config(c), surfels(ctx, c.capacity), preprocessor(ctx, c), predictor(ctx, c, camera()), fuser(ctx, c, camera()),
        frame(ctx, camera()), index(ctx, camera()), prediction(ctx, camera()) {}
  // Preprocesses f and predicts the index map at T (all active surfels), ready for fuser.run.
  void prepare(const Frame& f, const Eigen::Isometry3d& T, uint32_t time) {
    preprocessor.run(f, frame);
    predictor.run(surfels, T, time, 0.0f, index);
  }
  fusion::FusionStats fuse(const Frame& f, const Eigen::Isometry3d& T, uint32_t time) {
    prepare(f, T, time);
    return fuser.run(frame, T, time, index, surfels);
  }
  // The tracking prediction after fuse(), as FusionEngine refreshes it.
  void refresh(uint32_t first_new, float min_conf) {
    predictor.refresh(surfels, index, fuser.pixelSurfels(), fuser.surfelRemap(), first_new, min_conf, prediction);
  }
  fusion::FuseView fuseView(const Eigen::Isometry3d& T, uint32_t time) const {
    fusion::FuseView v;
    v.K = camera();
    v.T_world_camera = T;
    v.time = time;
    v.config = config;
    v.capacity = surfels.capacity;
    // The raw-depth vertices the fusion kernels back-project on the fly, here on the CPU.
    ImageF32 raw_depth(v.K.width, v.K.height);
    raw_depth.data = frame.raw_depth.download();
    std::vector<Eigen::Vector4f> raw_normals;  // not used by fusion
    kernels::vertexNormalReference(raw_depth, v.K, v.raw_vertex, raw_normals);
    v.normal = frame.normal[0].download();
    v.color = frame.color.download();
    return v;
  }
};

fusion::PredictView predictView(const FusionConfig& c, const Eigen::Isometry3d& T, uint32_t time, float min_conf) {
  return {camera(), T, time, min_conf, c};
}

// Field-wise comparison with the quantisation of each encoding as tolerance: position in float
// (1e-5 m), normals one snorm16 step or so, confidence and radius one half-float step, colour
// one RGB8 step. Returns the number of surfels that differ (and describes the first few).
size_t countDifferentSurfels(const std::vector<Surfel>& gpu, const std::vector<Surfel>& cpu, std::string& report) {
  std::ostringstream os;
  size_t bad = 0;
  if (gpu.size() != cpu.size()) os << "GPU has " << gpu.size() << " surfels, CPU " << cpu.size() << "\n";
  for (size_t i = 0; i < std::min(gpu.size(), cpu.size()); ++i) {
    const SurfelValues g = fusion::decodeSurfel(gpu[i]), c = fusion::decodeSurfel(cpu[i]);
    auto rel = [](float a, float b) { return std::abs(a - b) <= 2e-3f * std::max(std::abs(a), std::abs(b)) + 1e-7f; };
    bool color_ok = true;
    for (int k = 0; k < 3; ++k)
      color_ok = color_ok && std::abs(int((g.color >> (8 * k)) & 0xff) - int((c.color >> (8 * k)) & 0xff)) <= 1;
    const bool ok = (g.position - c.position).norm() < 1e-5f && g.normal.dot(c.normal) > 1.0f - 1e-6f &&
                    rel(g.confidence, c.confidence) && rel(g.radius, c.radius) && color_ok &&
                    g.init_time == c.init_time && g.last_seen == c.last_seen;
    if (!ok && ++bad <= 5)
      os << "surfel " << i << ": GPU p=" << g.position.transpose() << " n=" << g.normal.transpose()
         << " conf=" << g.confidence << " r=" << g.radius << " rgb=" << std::hex << g.color << std::dec << " t="
         << g.init_time << "/" << g.last_seen << "\n          CPU p=" << c.position.transpose()
         << " n=" << c.normal.transpose() << " conf=" << c.confidence << " r=" << c.radius << " rgb=" << std::hex
         << c.color << std::dec << " t=" << c.init_time << "/" << c.last_seen << "\n";
  }
  report = os.str();
  return bad + (gpu.size() != cpu.size() ? 1 : 0);
}

#define EXPECT_SURFELS_NEAR(gpu, cpu)                                        \
  do {                                                                       \
    std::string report_;                                                     \
    EXPECT_EQ(countDifferentSurfels(gpu, cpu, report_), 0u) << report_;      \
  } while (0)

size_t countDifferent(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
  return n;
}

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

// ---- fusion ----

// Checks every kernel of one Fuser::run against its reference, each on the GPU's inputs:
// association (claims, new flags) on the map before, update on the GPU's claims, append on the
// GPU's flags, cleanup + gather on the GPU's map before cleanup; and the stats against a
// CPU-only fusion step. Returns the GPU's stats.
fusion::FusionStats fuseAndCompare(Rig& rig, const Frame& f, const Eigen::Isometry3d& T, uint32_t time) {
  rig.prepare(f, T, time);
  const std::vector<Surfel> before = download(rig.surfels.map(), rig.surfels.count);
  const std::vector<uint32_t> index = rig.index.index_map.download();
  const fusion::FuseView view = rig.fuseView(T, time);
  const fusion::FusionStats stats = rig.fuser.run(rig.frame, T, time, rig.index, rig.surfels);
  const uint32_t n_before_cleanup = rig.surfels.count + stats.removed;
  const std::vector<Surfel> after_append = download(rig.surfels.spare(), n_before_cleanup);
  const std::vector<Surfel> after = download(rig.surfels.map(), rig.surfels.count);

  // fuse_associate.comp
  const fusion::Association assoc = fusion::fuseAssociateReference(before, index, view);
  const std::vector<uint32_t> claims = rig.fuser.claims().download(before.size());
  const std::vector<uint32_t> new_flags = rig.fuser.newFlags().download();
  EXPECT_LE(countDifferent(claims, assoc.claims), 2 + before.size() / 2000) << "claims";
  EXPECT_LE(countDifferent(new_flags, assoc.new_flags), 2 + new_flags.size() / 2000) << "new-surfel flags";

  // fuse_update.comp on the GPU's claims.
  std::vector<Surfel> cpu = before;
  fusion::fuseUpdateReference(cpu, claims, view);
  EXPECT_SURFELS_NEAR(std::vector<Surfel>(after_append.begin(), after_append.begin() + long(before.size())), cpu);

  // fuse_append.comp on the GPU's flags (over the GPU's updated map, so only appends differ).
  cpu.assign(after_append.begin(), after_append.begin() + long(before.size()));
  const uint32_t added = fusion::fuseAppendReference(cpu, new_flags, view);
  EXPECT_EQ(stats.added, added);
  EXPECT_SURFELS_NEAR(after_append, cpu);

  // fuse_cleanup.comp + surfel_gather.comp on the GPU's map before cleanup.
  const std::vector<uint32_t> keep = fusion::fuseCleanupReference(after_append, view);
  EXPECT_EQ(stats.removed, uint32_t(std::count(keep.begin(), keep.end(), 0u)));
  const std::vector<Surfel> kept = fusion::surfelGatherReference(after_append, keep);
  EXPECT_EQ(after.size(), kept.size());
  EXPECT_TRUE(after.size() == kept.size() && std::memcmp(after.data(), kept.data(), after.size() * sizeof(Surfel)) == 0)
      << "the gather copies surfels unchanged, in order";

  // The pixels' surfels (fuse_associate's choices, fuse_append's new surfels) on the GPU's
  // new-surfel flags, and surfel_gather.comp's remap.
  const uint32_t first_new = uint32_t(before.size());
  fusion::Association on_gpu_flags = assoc;
  on_gpu_flags.new_flags = new_flags;
  const std::vector<uint32_t> pixel_surfels = rig.fuser.pixelSurfels().download();
  EXPECT_LE(countDifferent(pixel_surfels, fusion::pixelSurfelsReference(on_gpu_flags, first_new, stats.added)),
            2 + new_flags.size() / 2000)
      << "pixel surfels";
  const std::vector<uint32_t> remap = rig.fuser.surfelRemap().download(n_before_cleanup);
  EXPECT_EQ(countDifferent(remap, fusion::surfelRemapReference(keep)), 0u) << "remap";

  // predict_refresh.comp on the GPU's splat keys, pixel surfels and remap, then the gather.
  constexpr float kMinConf = 0.5f;  // new surfels near the image centre pass, those further out not
  rig.refresh(first_new, kMinConf);
  std::vector<uint32_t> keys;
  for (uint64_t k : rig.index.splat_key.download()) keys.push_back(uint32_t(k));
  const std::vector<uint32_t> ids =
      fusion::predictRefreshReference(after, keys, pixel_surfels, remap, first_new, kMinConf);
  EXPECT_EQ(countDifferent(rig.prediction.index_map.download(), ids), 0u) << "refreshed prediction";
  const fusion::PredictedMaps maps = fusion::predictGatherReference(after, ids, predictView(rig.config, T, time, kMinConf));
  const auto vertex = rig.prediction.vertex[0].download(), normal = rig.prediction.normal[0].download();
  size_t vertex_differs = 0, normal_differs = 0;
  for (size_t i = 0; i < vertex.size(); ++i) {
    vertex_differs += (vertex[i] - maps.vertex[i]).norm() > 1e-5f * (1.0f + std::abs(maps.vertex[i].z()));
    normal_differs += (normal[i] - maps.normal[i]).norm() > 1e-6f;
  }
  EXPECT_LE(vertex_differs, vertex.size() / 1000) << "refreshed prediction: vertices";
  EXPECT_EQ(normal_differs, 0u) << "refreshed prediction: normals";
  EXPECT_EQ(countDifferent(rig.prediction.color.download(), maps.color), 0u) << "refreshed prediction: colours";

  // The whole step on the CPU alone.
  std::vector<Surfel> cpu_map = before;
  const fusion::FusionStats cpu_stats = fusion::fuseReference(cpu_map, index, view);
  EXPECT_NEAR(double(cpu_stats.added), double(stats.added), 2 + 1e-3 * stats.added);
  EXPECT_NEAR(double(cpu_stats.removed), double(stats.removed), 2 + 1e-3 * stats.removed);
  EXPECT_EQ(cpu_stats.map_full, stats.map_full);
  return stats;
}

TEST_F(KernelParityTest, FusionKernelsMatchWithEdgeCases) {
  Scene scene(ctx());
  FusionConfig config;
  config.capacity = 60000;
  Rig rig(ctx(), config);
  const uint32_t t0 = 300;  // late enough for surfels last updated at frame 50 to be "old"

  // Empty map: every valid pixel becomes a surfel, in pixel order.
  const fusion::FusionStats s0 = fuseAndCompare(rig, scene.frame(Eigen::Isometry3d::Identity(), 0),
                                                Eigen::Isometry3d::Identity(), t0);
  const fusion::FuseView v0 = rig.fuseView(Eigen::Isometry3d::Identity(), t0);
  uint32_t measured = 0;  // pixels with a vertex and a normal (depth edges have no normal)
  for (size_t i = 0; i < v0.raw_vertex.size(); ++i) measured += v0.raw_vertex[i].w() > 0 && v0.normal[i].w() > 0;
  EXPECT_GT(measured, rig.frame.valid_pixels * 9 / 10);
  EXPECT_EQ(s0.added, measured);
  EXPECT_EQ(s0.removed, 0u);

  // Hand-built surfels next to the fused ones, in world = first camera coordinates (the far
  // wall is the plane z = 2 m, facing the camera; the box and sphere are nearer). Their
  // creation frames are unique in the map, so they can be found after fusion.
  const Eigen::Isometry3d T1 = pose(0.04, 0.01, 0.02, 3.0);
  const Eigen::Vector3f out_of_view(3.0f, 0.0f, 1.0f);
  const Eigen::Vector3f facing(0, 0, -1);
  auto tilted = [](double deg) {  // about the x axis, away from facing the camera
    return Eigen::Vector3f(0.0f, float(std::sin(deg * M_PI / 180)), -float(std::cos(deg * M_PI / 180)));
  };
  auto onWall = [&](int u, int v, float in_front_m) {
    const Eigen::Vector3f p = v0.raw_vertex[size_t(v) * camera().width + size_t(u)].head<3>();
    return Eigen::Vector3f(p * (1.0f - in_front_m / p.z()));
  };
  for (const auto& [u, v] : {std::pair{45, 95}, std::pair{60, 95}, std::pair{70, 95}})
    ASSERT_NEAR(onWall(u, v, 0.0f).z(), 2.0f, 1e-3f) << "pixel (" << u << ", " << v << ") sees the far wall";
  struct Probe {
    const char* what;
    Eigen::Vector3f position, normal;
    float conf, radius;
    uint32_t init_time, last_seen;
    bool kept, updated;
  };
  const Probe probes[] = {
      {"unstable, old, out of view", out_of_view, facing, 3.0f, 0.004f, 50, 50, false, false},
      {"stable, old, out of view", out_of_view + Eigen::Vector3f(0, 0.2f, 0), facing, 20.0f, 0.004f, 51, 51, true,
       false},
      {"unstable, created long ago, updated at t0", out_of_view + Eigen::Vector3f(0, 0.6f, 0), facing, 3.0f, 0.004f, 52,
       t0, true, false},
      {"unstable, young, out of view", out_of_view + Eigen::Vector3f(0, 0.4f, 0), facing, 3.0f, 0.004f, t0 - 1, t0, true,
       false},
      {"unstable floater in front of the wall (free space)", Eigen::Vector3f(-0.25f, 0.25f, 1.0f), facing, 3.0f, 0.004f,
       t0 - 2, t0, false, false},
      {"stable floater in front of the wall", Eigen::Vector3f(-0.15f, 0.25f, 1.0f), facing, 20.0f, 0.004f, t0 - 3, t0, true,
       false},
      // Beyond the 5 cm free-space margin (and the association window).
      {"unstable, 7 cm in front of the wall (free space)", onWall(45, 95, 0.07f), facing, 3.0f, 0.004f, t0 - 4, t0, false,
       false},
      // 3 cm in front: nearer than the splat depth tolerance (1 %), within the association window.
      {"stable, normal 43 degrees off the wall's", onWall(60, 95, 0.03f), tilted(43), 20.0f, 0.02f, t0 - 5, t0, true, true},
      {"stable, normal 47 degrees off the wall's", onWall(70, 95, 0.03f), tilted(47), 20.0f, 0.02f, t0 - 6, t0, true, false},
  };
  std::vector<Surfel> map = download(rig.surfels.map(), rig.surfels.count);
  for (const Probe& p : probes) {
    SurfelValues s;
    s.position = p.position;
    s.normal = p.normal;
    s.confidence = p.conf;
    s.radius = p.radius;
    s.color = 0xff00ffu;
    s.init_time = p.init_time;
    s.last_seen = p.last_seen;
    map.push_back(fusion::encodeSurfel(s));
  }
  upload(rig.surfels, map);

  const fusion::FusionStats s1 = fuseAndCompare(rig, scene.frame(T1, 1), T1, t0 + 1);
  EXPECT_GT(s1.added, 100u) << "the moved camera sees new surfaces";
  EXPECT_GE(s1.removed, 3u);
  std::vector<SurfelValues> after;
  for (const Surfel& s : download(rig.surfels.map(), rig.surfels.count)) after.push_back(fusion::decodeSurfel(s));
  for (const Probe& p : probes) {
    const auto it = std::find_if(after.begin(), after.end(), [&](const SurfelValues& s) { return s.init_time == p.init_time; });
    EXPECT_EQ(it != after.end(), p.kept) << p.what;
    if (it != after.end()) {
      EXPECT_EQ(it->last_seen, p.updated ? t0 + 1 : p.last_seen) << p.what << (p.updated ? ": not fused" : ": fused");
    }
  }
  // Most of the map was seen again and confirmed.
  size_t updated = 0;
  for (const auto& s : after) updated += s.last_seen == t0 + 1 && s.init_time == t0;
  EXPECT_GT(updated, size_t(s0.added) / 2);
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

TEST_F(KernelParityTest, FullMapAppendsUpToCapacityInPixelOrder) {
  Scene scene(ctx());
  FusionConfig config;
  config.capacity = 5000;  // less than one frame's pixels
  Rig rig(ctx(), config);
  const fusion::FusionStats s0 =
      fuseAndCompare(rig, scene.frame(Eigen::Isometry3d::Identity(), 0), Eigen::Isometry3d::Identity(), 0);
  EXPECT_TRUE(s0.map_full);
  EXPECT_EQ(s0.added, config.capacity);
  EXPECT_EQ(rig.surfels.count, config.capacity);
  // Full already: the next frame updates and adds nothing.
  const Eigen::Isometry3d T1 = pose(0.02, 0, 0, 1.0);
  const fusion::FusionStats s1 = fuseAndCompare(rig, scene.frame(T1, 1), T1, 1);
  EXPECT_TRUE(s1.map_full);
  EXPECT_EQ(s1.added, 0u);
}

TEST_F(KernelParityTest, FrameWithoutDepthOnAnEmptyMapAddsNothing) {
  FusionConfig config;
  config.capacity = 1000;
  Rig rig(ctx(), config);
  Frame blank;
  blank.intrinsics = camera();
  blank.depth = ImageF32(camera().width, camera().height, 0.0f);
  const fusion::FusionStats s = fuseAndCompare(rig, blank, Eigen::Isometry3d::Identity(), 0);
  EXPECT_EQ(s.added, 0u);
  EXPECT_EQ(s.removed, 0u);
  EXPECT_FALSE(s.map_full);
  EXPECT_EQ(rig.surfels.count, 0u);
}

}  // namespace
}  // namespace vklabel
