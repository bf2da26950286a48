#pragma once
// What the kernel parity tests share: the stages on one surfel store as FusionEngine runs them
// (Rig), the scene they fuse, and comparisons whose tolerances are the encodings' quantisation.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/fusion/reference/fusion_reference.h"
#include "core/fusion/fuse.h"
#include "core/fusion/predict.h"
#include "core/fusion/preprocess.h"
#include "core/kernels/reference/depth_kernels_reference.h"
#include "core/render/shaded_renderer.h"
#include "core/synth/synth.h"
#include "tests/fusion/stage_fixtures.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"
#include "tests/support/raycast.h"

namespace vklabel::parity_test {

using KernelParityTest = test::GpuTest;
using fusion::FusionConfig;
using fusion::Surfel;
using fusion::SurfelValues;
constexpr uint32_t kEmpty = VKL_EMPTY_KEY;

inline Intrinsics camera() { return test::centredCamera(160, 120, 140); }

inline Eigen::Isometry3d pose(double tx, double ty, double tz, double ry_deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(ry_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() << tx, ty, tz;
  return T;
}

// A textured room with a box and a sphere (slanted, curved and occluding surfaces).
struct Scene : test::RoomScene {
  explicit Scene(const gpu::Context& ctx) : RoomScene(ctx, camera(), {.size = {3.0f, 2.5f, 4.0f}}) {}
};

inline std::vector<Surfel> download(const gpu::RawBuffer& buffer, uint32_t count) {
  std::vector<Surfel> out(count);
  if (count) buffer.downloadBytes(out.data(), count * sizeof(Surfel));
  return out;
}

inline void upload(fusion::SurfelStore& store, const std::vector<Surfel>& surfels) {
  if (!surfels.empty()) store.buffers[store.current].uploadBytes(surfels.data(), surfels.size() * sizeof(Surfel));
  store.count = uint32_t(surfels.size());
}

// The fusion stages on one store, as FusionEngine runs them.
struct Rig : test::FusionStages {
  fusion::PreprocessedFrame frame;
  fusion::ModelPrediction index, prediction;  // fusion's index map; the tracking prediction refreshed from it

  Rig(const gpu::Context& ctx, const FusionConfig& c)
      : FusionStages(ctx, c, camera(), c.capacity), frame(ctx, camera()), index(ctx, camera()),
        prediction(ctx, camera()) {}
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

inline fusion::PredictView predictView(const FusionConfig& c, const Eigen::Isometry3d& T, uint32_t time, float min_conf) {
  return {camera(), T, time, min_conf, c};
}

// Field-wise comparison with the quantisation of each encoding as tolerance: position in float
// (1e-5 m), normals one snorm16 step or so, confidence and radius one half-float step, colour
// one RGB8 step. Returns the number of surfels that differ (and describes the first few).
inline size_t countDifferentSurfels(const std::vector<Surfel>& gpu, const std::vector<Surfel>& cpu, std::string& report) {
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

inline size_t countDifferent(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  size_t n = 0;
  for (size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
  return n;
}

}  // namespace vklabel::parity_test
