#include "core/fusion/fusion_engine.h"

#include <chrono>
#include <cstring>
#include <optional>

#include "core/fusion/fuse.h"
#include "core/fusion/predict.h"
#include "core/fusion/preprocess.h"
#include "core/fusion/track.h"
#include "core/io/ply.h"
#include "core/fusion/layout.h"
#include "core/fusion/surfel_codec.h"
#include "core/util/thread_pool.h"

namespace vklabel::fusion {

namespace L = fusion::layout;

const char* statusName(TrackingStatus s) {
  switch (s) {
    case TrackingStatus::First: return "first";
    case TrackingStatus::Tracked: return "tracked";
    case TrackingStatus::Lost: return "lost";
    case TrackingStatus::Relocalised: return "relocalised";
  }
  return "?";
}

struct FusionEngine::Impl {
  const gpu::Context& ctx;
  Intrinsics K;
  SurfelStore surfels;
  Preprocessor preprocessor;
  ModelPredictor predictor;
  Tracker tracker;
  Fuser fuser;
  LoopCloser loop;
  FernDatabase ferns;
  std::vector<Eigen::Isometry3d> trajectory;  // per processed frame, corrected by loop closures
  PreprocessedFrame frame;
  ModelPrediction prediction;  // at the last fused pose, for tracking
  ModelPrediction index;       // at the current pose, for fusion
  Eigen::Isometry3d T_last = Eigen::Isometry3d::Identity();
  uint32_t time = 0;
  bool has_map = false;
  uint32_t submissions;  // per fused frame (FusionConfig::frame_submissions, resolved)
  // Encodes the frame's fern code while the GPU preprocesses and tracks: the code needs only the
  // frame, and its reads of a freshly decoded frame miss the caches (docs/fusion.md, "Ferns").
  // Only when loop closure or relocalisation uses the ferns.
  std::optional<util::ThreadPool> fern_worker;

  Impl(const gpu::Context& c, const Intrinsics& k, const FusionConfig& cfg)
      : ctx(c), K(k), surfels(c, cfg.capacity), preprocessor(c, cfg), predictor(c, cfg, k), tracker(c, cfg),
        fuser(c, cfg, k), loop(c, cfg, k), ferns(cfg.ferns), frame(c, k), prediction(c, k), index(c, k),
        submissions(cfg.frame_submissions ? cfg.frame_submissions
                                          : c.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 3u : 2u) {
    if (cfg.loop_closure || cfg.relocalisation) fern_worker.emplace(1, 1);
  }
};

FusionEngine::FusionEngine(const gpu::Context& ctx, const Intrinsics& K, const FusionConfig& config)
    : config_(config) {
  VKL_CHECK(K.width >= 32 && K.height >= 32 && K.width % 4 == 0 && K.height % 4 == 0)
      << "fusion needs an image size divisible by 4 (3 pyramid levels), got " << K.width << "x" << K.height;
  static_assert(FusionConfig::kMaxCapacity == (1u << VKL_SPLAT_INDEX_BITS) - 1);
  VKL_CHECK(config.capacity >= 1 && config.capacity <= FusionConfig::kMaxCapacity)
      << "fusion: capacity must be between 1 and " << FusionConfig::kMaxCapacity << " surfels, got " << config.capacity;
  VKL_CHECK(config.frame_submissions <= 3 && config.frame_submissions != 1)
      << "fusion parameter frame_submissions: 2, 3 or 0 (by device), got " << config.frame_submissions;
  impl_ = std::make_unique<Impl>(ctx, K, config);
}

FusionEngine::~FusionEngine() = default;

uint32_t FusionEngine::surfelCount() const { return impl_->surfels.count; }

FrameResult FusionEngine::processFrame(const Frame& f) {
  Impl& m = *impl_;
  using clock = std::chrono::steady_clock;
  auto ms = [](clock::time_point a, clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  FrameResult r;
  r.index = f.index;
  r.timestamp = f.timestamp;
  const bool use_ferns = m.fern_worker.has_value();
  const auto t0 = clock::now();
  std::vector<uint8_t> code;  // fern code of this frame, from the worker
  // The job reads f and writes code, both on this stack: every exit waits for it.
  struct JoinOnExit {
    std::optional<util::ThreadPool>& pool;
    ~JoinOnExit() {
      // The job's error surfaces through fernCode(); here (unwinding, or a frame that needed no
      // code) it is dropped.
      try {
        if (pool) pool->wait();
      } catch (...) {
      }
    }
  } join{m.fern_worker};
  if (use_ferns) m.fern_worker->submit([&] { code = m.ferns.encode(f); });
  auto fernCode = [&]() -> const std::vector<uint8_t>& {
    m.fern_worker->wait();  // only called where loop closure or relocalisation is on
    return code;
  };
  // Preprocessing and tracking in one submission: the CPU needs the pose and the lost decision
  // (which decides whether the frame is fused) before it records fusion.
  m.ctx.submitAndWait([&](VkCommandBuffer cmd) {
    m.preprocessor.record(cmd, f, m.frame);
    if (!m.has_map) return;
    m.ctx.markStage(cmd, "track");
    m.tracker.record(cmd, m.frame, m.prediction, m.T_last);
  }, "preprocess");
  m.preprocessor.finish(m.frame);
  const auto t1 = clock::now();
  Eigen::Isometry3d T = m.T_last;
  if (!m.has_map) {
    r.status = TrackingStatus::First;
  } else {
    TrackingResult tr = m.tracker.result(m.frame, m.T_last);
    r.status = tr.lost ? TrackingStatus::Lost : TrackingStatus::Tracked;
    if (tr.lost && config_.relocalisation && !m.ferns.keyframes().empty()) {
      // Relocalisation (ElasticFusion Sec. 6): the most similar keyframe's pose, verified by
      // tracking the frame against the whole map predicted there.
      const FernMatch fm = m.ferns.bestMatch(fernCode(), m.time);
      if (fm.keyframe >= 0 && fm.dissimilarity <= config_.fern_match_dissimilarity) {
        const auto tl = clock::now();
        const Eigen::Isometry3d T_kf = m.ferns.keyframes()[size_t(fm.keyframe)].T_world_camera;
        ModelPrediction& view = m.loop.scratch();
        m.predictor.run(m.surfels, T_kf, m.time, config_.prediction_min_confidence, view, ModelPredictor::Filter::All);
        const TrackingResult rr = m.tracker.run(m.frame, view, T_kf);
        if (!rr.lost) {
          tr = rr;
          r.status = TrackingStatus::Relocalised;
          m.loop.deformer().reactivate(m.surfels, view, m.K, m.time, config_.fuse_depth_window_m);  // the old surface
          r.loop.kind = LoopKind::Relocalisation;
          r.loop.correction_m = (rr.T_world_camera.translation() - m.T_last.translation()).norm();
          r.loop.rmse_m = rr.rmse_m;
          r.loop.inlier_fraction = rr.inlier_fraction;
        }
        r.loop.ms = ms(tl, clock::now());
      }
    }
    r.icp_rmse_m = tr.rmse_m;
    r.inlier_fraction = tr.inlier_fraction;
    r.inliers = tr.inliers;
    r.condition = tr.condition;
    r.track_steps = tr.steps;
    r.lost_reason = tr.lost ? tr.lost_reason : "";
    T = tr.T_world_camera;
  }
  const auto t2 = clock::now();
  const bool fused = r.status != TrackingStatus::Lost;
  const uint32_t first_new = m.surfels.count;  // the index of the frame's first new surfel
  // Loop closure (ElasticFusion Sec. 5): only once surfels can have become inactive.
  const bool loop_check = config_.loop_closure && r.status == TrackingStatus::Tracked &&
                          m.time > config_.active_window &&
                          m.time % std::max(config_.loop_check_interval, 1u) == 0;
  std::optional<double> inactive_bound;  // the local loop check's coverage test, from fusion's splat
  const float min_conf = m.time < config_.warmup_frames ? 0.0f : config_.prediction_min_confidence;
  auto t3 = t2;
  if (fused) {
    // The index prediction and fusion in one submission, then cleanup and the tracking
    // prediction, in the same one (frame_submissions 2) or, once the CPU has read the new
    // surfels' count, in a second (3).
    auto recordCleanup = [&](VkCommandBuffer cmd) {
      m.ctx.markStage(cmd, "cleanup");
      m.fuser.recordCleanup(cmd, m.frame, m.surfels);
      if (!config_.reuse_fusion_splat) return;
      m.ctx.markStage(cmd, ModelPredictor::profileLabel(ModelPredictor::Maps::All));
      m.predictor.recordRefresh(cmd, m.surfels, m.index, m.fuser.pixelSurfels(), m.fuser.surfelRemap(), first_new,
                                min_conf, m.prediction);
    };
    m.ctx.submitAndWait([&](VkCommandBuffer cmd) {
      m.predictor.record(cmd, m.surfels, T, m.time, 0.0f, m.index, ModelPredictor::Filter::Active,
                         ModelPredictor::Maps::IndexOnly,
                         loop_check ? std::optional(config_.prediction_min_confidence) : std::nullopt);
      m.ctx.markStage(cmd, "fuse");
      m.fuser.recordFuse(cmd, m.frame, T, m.time, m.index, m.surfels);
      if (m.submissions == 2) recordCleanup(cmd);
    }, ModelPredictor::profileLabel(ModelPredictor::Maps::IndexOnly));
    if (loop_check) inactive_bound = m.predictor.inactiveCoverageBound(T);
    FusionStats fs = m.fuser.finishFuse(m.surfels);
    if (m.submissions == 3) m.ctx.submitAndWait(recordCleanup, "cleanup");
    m.fuser.finishCleanup(m.surfels, fs);
    r.added = fs.added;
    r.removed = fs.removed;
    r.map_full = fs.map_full;
    m.has_map = true;
    t3 = clock::now();
    if (!config_.reuse_fusion_splat) m.predictor.run(m.surfels, T, m.time, min_conf, m.prediction);
  }
  const auto t4 = clock::now();
  if (loop_check) {
    LoopCloser::Result lr = m.loop.close(LoopKind::Local, m.surfels, m.prediction, T, m.time, m.predictor, m.tracker,
                                         m.trajectory, m.ferns.keyframes(), inactive_bound);
    if (!lr.accepted) {
      // Global: a keyframe from before the active window that looks like this frame.
      const FernMatch fm = m.ferns.bestMatch(fernCode(), m.time - config_.active_window);
      if (fm.keyframe >= 0 && fm.dissimilarity <= config_.fern_match_dissimilarity) {
        const LoopEvent local = lr.event;
        lr = m.loop.close(LoopKind::Global, m.surfels, m.prediction,
                          m.ferns.keyframes()[size_t(fm.keyframe)].T_world_camera, m.time, m.predictor, m.tracker,
                          m.trajectory, m.ferns.keyframes());
        lr.event.ms += local.ms;
        lr.event.cost += local.cost;
        if (!lr.accepted) lr.event.rejected = local.rejected + " | " + lr.event.rejected;
      }
    }
    r.loop = lr.event;
    if (lr.accepted) {
      T = lr.T_world_camera;
      m.predictor.run(m.surfels, T, m.time, min_conf, m.prediction);
    }
  }
  if (use_ferns && (r.status == TrackingStatus::Tracked || r.status == TrackingStatus::First))
    r.keyframe = m.ferns.addIfNovel(fernCode(), T, m.time);
  const auto t5 = clock::now();
  if (fused) m.T_last = T;
  m.trajectory.push_back(T);
  ++m.time;
  r.T_world_camera = T;
  r.surfels = m.surfels.count;
  r.ms_preprocess = ms(t0, t1);
  r.ms_track = ms(t1, t2);
  r.ms_fuse = ms(t2, t3);
  r.ms_predict = ms(t3, t4);
  r.ms_loop = ms(t4, t5);
  return r;
}

const std::vector<Eigen::Isometry3d>& FusionEngine::trajectory() const { return impl_->trajectory; }
size_t FusionEngine::keyframes() const { return impl_->ferns.keyframes().size(); }

MapSnapshot FusionEngine::snapshotMap() const {
  static_assert(sizeof(L::Surfel) == MapSnapshot::kWordsPerSurfel * sizeof(uint32_t));
  const Impl& m = *impl_;
  MapSnapshot snapshot;
  snapshot.words_.resize(size_t(m.surfels.count) * MapSnapshot::kWordsPerSurfel);
  if (m.surfels.count > 0) m.surfels.map().downloadBytes(snapshot.words_.data(), m.surfels.count * sizeof(L::Surfel));
  return snapshot;
}

SurfelMap MapSnapshot::decode() const {
  SurfelMap map;
  map.surfels.reserve(size());
  for (size_t i = 0; i < size(); ++i) {
    L::Surfel s;
    std::memcpy(&s, words_.data() + i * kWordsPerSurfel, sizeof(s));
    const SurfelValues v = decodeSurfel(s);
    SurfelPoint p;
    p.position = v.position;
    p.normal = v.normal;
    p.color = {uint8_t(v.color & 0xff), uint8_t((v.color >> 8) & 0xff), uint8_t((v.color >> 16) & 0xff)};
    p.confidence = v.confidence;
    p.radius = v.radius;
    p.init_time = v.init_time;
    p.last_seen = v.last_seen;
    map.surfels.push_back(p);
  }
  return map;
}

void writeSurfelPly(const std::string& path, const SurfelMap& map, float min_confidence) {
  io::PlyData ply;
  io::PlyScalar radius{.name = "radius"}, confidence{.name = "confidence"};
  for (const SurfelPoint& s : map.surfels) {
    if (s.confidence < min_confidence) continue;
    ply.positions.push_back(s.position);
    ply.normals.push_back(s.normal);
    ply.colors.push_back(s.color.cast<float>() / 255.0f);
    radius.values.push_back(s.radius);
    confidence.values.push_back(s.confidence);
  }
  ply.scalars = {std::move(radius), std::move(confidence)};
  io::writePly(path, ply, {.comment = "vklabel surfel map: world = first camera, metres"});
}

}  // namespace vklabel::fusion
