// vklabel bench kernels: GPU time of each building block at a chosen resolution, from
// timestamp queries (median over repeats), then model prediction and tracking on the same frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/fusion/predict.h"
#include "core/fusion/preprocess.h"
#include "core/fusion/surfel_codec.h"
#include "core/fusion/track.h"
#include "core/gpu/context.h"
#include "core/gpu/pipeline.h"
#include "core/gpu/timing.h"
#include "core/kernels/depth_kernels.h"
#include "core/kernels/reduction.h"
#include "core/fusion/layout.h"
#include "tools/vklabel/bench/bench.h"
#include "tools/vklabel/gpu_options.h"

namespace vklabel::cli {

namespace {

struct KernelBenchOptions {
  int width = 640;
  int height = 480;
  int repeats = 50;
  uint32_t bilateral_lattice = 2;  // kernels::BilateralConfig::lattice
};

// A plausible depth frame: a tilted floor, a sphere, sensor-like noise and holes.
ImageF32 syntheticDepth(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  ImageF32 d(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      float z = 1.5f + 0.8f * float(v) / float(h);
      const float du = float(u - w / 2) / float(w), dv = float(v - h / 2) / float(h);
      const float r2 = du * du + dv * dv;
      if (r2 < 0.04f) z = std::min(z, 1.0f + 0.5f * std::sqrt(r2));
      d.at(u, v) = uni(rng) < 0.03f ? 0.0f : z + noise(rng);
    }
  return d;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Model prediction (splat, gather, pyramids) of a map with `layers` surfels per
// valid pixel of the depth frame, each layer 2 mm behind the last and shifted by a third of a
// pixel (a fused map holds several overlapping surfels per pixel), seen from the camera.
void benchPrediction(gpu::Context& ctx, const Intrinsics& K, const ImageF32& depth, int repeats) {
  constexpr int kLayers = 3;
  std::vector<fusion::layout::Surfel> map;
  for (int layer = 0; layer < kLayers; ++layer)
    for (int v = 0; v < depth.height; ++v)
      for (int u = 0; u < depth.width; ++u) {
        const float z = depth.at(u, v);
        if (z <= 0.0f) continue;
        fusion::SurfelValues s;
        const float uu = float(u) + float(layer) / 3.0f, vv = float(v) + float(layer) / 3.0f, zz = z + 0.002f * layer;
        s.position = {float((uu - K.cx) / K.fx) * zz, float((vv - K.cy) / K.fy) * zz, zz};
        s.normal = -s.position.normalized();
        s.radius = 1.41421356f * zz / float(K.fx);  // ElasticFusion's initial radius, facing the camera
        s.confidence = 10.0f;
        s.color = 0x808080u;
        map.push_back(fusion::encodeSurfel(s));
      }
  fusion::FusionConfig config;
  fusion::SurfelStore store(ctx, uint32_t(map.size()));
  store.buffers[0].uploadBytes(map.data(), map.size() * sizeof(fusion::layout::Surfel));
  store.count = uint32_t(map.size());
  fusion::ModelPredictor predictor(ctx, config, K);
  fusion::ModelPrediction out(ctx, K);
  std::vector<double> all, index_only;
  gpu::Profiler profiler(ctx);
  for (int rep = 0; rep < repeats + 1; ++rep)
    for (const auto maps : {fusion::ModelPredictor::Maps::All, fusion::ModelPredictor::Maps::IndexOnly}) {
      profiler.resetSubmissions();
      predictor.run(store, Eigen::Isometry3d::Identity(), 1, 0.0f, out, fusion::ModelPredictor::Filter::Active, maps);
      if (rep > 0)
        (maps == fusion::ModelPredictor::Maps::All ? all : index_only)
            .push_back(profiler.submissionMs()[fusion::ModelPredictor::profileLabel(maps)]);
    }
  std::printf("model prediction, %zu surfels (%d per valid pixel):\n", map.size(), kLayers);
  std::printf("  %-28s %9.3f ms\n", "splats + gather + pyramids", median(all));
  std::printf("  %-28s %9.3f ms\n", "splats + index map only", median(index_only));

  // Tracking of the depth frame (with a colour pattern) against that prediction from a pose
  // 1 cm and 0.5 degrees away: one level-0 terms pass + solve, and the whole coarse-to-fine run.
  Frame f;
  f.depth = depth;
  f.intrinsics = K;
  f.color = ImageRgb8(depth.width, depth.height);
  for (int v = 0; v < depth.height; ++v)
    for (int u = 0; u < depth.width; ++u) {
      const auto g = uint8_t(128 + 100 * std::sin(0.11 * u) * std::cos(0.07 * v));
      for (int c = 0; c < 3; ++c) f.color.at(u, v, c) = g;
    }
  fusion::Preprocessor preprocessor(ctx, config);
  fusion::PreprocessedFrame frame(ctx, K);
  preprocessor.run(f, frame);
  predictor.run(store, Eigen::Isometry3d::Identity(), 1, 0.0f, out);
  Eigen::Isometry3d T_init = Eigen::Isometry3d::Identity();
  T_init.translation() = Eigen::Vector3d(0.01, 0.0, 0.0);
  T_init.linear() = Eigen::AngleAxisd(0.5 * 3.14159265358979 / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  fusion::FusionConfig one = config;
  one.icp_iterations = {1, 0, 0};
  std::printf("tracking (ICP + photometric), %zu valid pixels:\n", size_t(frame.valid_pixels));
  for (const auto& [name, c] : {std::pair{"one level-0 iteration", one}, std::pair{"all levels (10/5/4)", config}}) {
    fusion::Tracker tracker(ctx, c);
    std::vector<double> ms;
    for (int rep = 0; rep < repeats + 1; ++rep) {
      profiler.resetSubmissions();
      tracker.run(frame, out, T_init);
      if (rep > 0) ms.push_back(profiler.submissionMs()["track"]);
    }
    std::printf("  %-28s %9.3f ms\n", name, median(ms));
  }
}

void benchKernels(const GlobalOptions& global, const KernelBenchOptions& o) {
  gpu::Context ctx(contextOptions(global));
  VKL_CHECK(ctx.info().timestamps) << "device '" << ctx.info().name << "' has no timestamp queries";
  const int w = o.width, h = o.height;
  const size_t n = size_t(w) * h;
  const Intrinsics K = benchIntrinsics(w, h);

  kernels::BilateralFilter bilateral(ctx, {.lattice = o.bilateral_lattice});
  kernels::PyramidDown pyr_down(ctx, kernels::PyramidKind::Depth);
  kernels::VertexNormalMap vnmap(ctx);
  kernels::NormalEquationReducer reducer(ctx);
  kernels::StreamCompaction compaction(ctx);

  const ImageF32 depth = syntheticDepth(w, h, 7);
  gpu::Buffer<float> raw(ctx, n);
  raw.upload(depth.data);
  kernels::PyramidBuffers pyr(ctx, w, h);
  gpu::Buffer<Eigen::Vector4f> vertices(ctx, n), normals(ctx, n);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uni(-1.0f, 1.0f);
  std::vector<kernels::NormalEquationRow> rows(n);
  for (auto& r : rows) {
    for (float& j : r.J) j = uni(rng);
    r.residual = uni(rng) * 0.01f;
    r.weight = uni(rng) > -0.6f ? 1.0f : 0.0f;
  }
  gpu::Buffer<kernels::NormalEquationRow> row_buf(ctx, n);
  row_buf.upload(rows);
  gpu::Buffer<float> reduced(ctx, VKL_REDUCE_STRIDE);
  std::vector<uint32_t> flags(n);
  for (auto& f : flags) f = uni(rng) > 0.0f ? 1u : 0u;
  gpu::Buffer<uint32_t> flag_buf(ctx, n), sums(ctx, compaction.blocks(uint32_t(n)) + 1),
      indices(ctx, n);
  flag_buf.upload(flags);

  const std::string bilateral_name = "bilateral (r=6, lattice " + std::to_string(o.bilateral_lattice) + ")";
  const char* names[] = {bilateral_name.c_str(), "pyramid, 2 levels down", "vertex+normal map",
                         "normal-equation reduction", "stable stream compaction"};
  constexpr int kKernels = 5;
  std::vector<std::vector<double>> ms(kKernels);
  gpu::GpuTimer timer(ctx, kKernels + 1);
  for (int rep = 0; rep < o.repeats + 1; ++rep) {
    ctx.submitAndWait([&](VkCommandBuffer cmd) {
      timer.reset(cmd);
      timer.mark(cmd, 0);
      bilateral.record(cmd, raw, pyr.level[0], w, h);
      gpu::computeBarrier(cmd);
      timer.mark(cmd, 1);
      kernels::recordPyramid(cmd, pyr_down, pyr);
      timer.mark(cmd, 2);
      vnmap.record(cmd, pyr.level[0], K, vertices, normals);
      gpu::computeBarrier(cmd);
      timer.mark(cmd, 3);
      reducer.record(cmd, row_buf, uint32_t(n), reduced);
      timer.mark(cmd, 4);
      compaction.record(cmd, flag_buf, uint32_t(n), sums, indices);
      timer.mark(cmd, 5);
    });
    if (rep == 0) continue;  // first run warms caches and the JIT (lavapipe)
    const auto ticks = timer.read(kKernels + 1);
    for (int k = 0; k < kKernels; ++k) ms[k].push_back(timer.elapsedMs(ticks, k, k + 1));
  }
  std::printf("device: %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver.c_str());
  std::printf("resolution %dx%d, %d repeats, GPU timestamps, median (min) per kernel:\n", w, h, o.repeats);
  double total = 0.0;
  for (int k = 0; k < kKernels; ++k) {
    const double med = median(ms[k]);
    total += med;
    std::printf("  %-28s %9.3f ms  (min %.3f)\n", names[k], med, *std::min_element(ms[k].begin(), ms[k].end()));
  }
  std::printf("  %-28s %9.3f ms\n", "sum", total);
  benchPrediction(ctx, K, depth, o.repeats);
}

}  // namespace

void registerBenchKernels(CLI::App& bench, const GlobalOptions& global) {
  auto o = std::make_shared<KernelBenchOptions>();
  CLI::App* k = bench.add_subcommand("kernels", "Time each GPU building block (bilateral filter, pyramid, "
                                                 "vertex/normal maps, normal-equation reduction, compaction)");
  k->add_option("--width", o->width, "Image width")->check(CLI::Range(16, 8192));
  k->add_option("--height", o->height, "Image height")->check(CLI::Range(16, 8192));
  k->add_option("--repeats", o->repeats, "Timed repetitions (median reported)")->check(CLI::Range(1, 100000));
  k->add_option("--bilateral-lattice", o->bilateral_lattice,
                "The bilateral filter's taps: 1 every tap, 2 du + dv even, 4 du and dv even (the fusion parameter "
                "bilateral_lattice, default 2)")
      ->check(CLI::IsMember({1u, 2u, 4u}))
      ->capture_default_str();
  k->callback([&global, o] { benchKernels(global, *o); });
}

}  // namespace vklabel::cli
