#pragma once
// Every threshold of the fusion engine, with ElasticFusion's default (Whelan et al. IJRR'16,
// github.com/mp3guy/ElasticFusion) next to ours where they differ.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/fusion/loop/deformation_graph.h"
#include "core/fusion/loop/ferns.h"

namespace vklabel::fusion {

struct FusionConfig {
  // The splat index key holds 26 bits of surfel index (VKL_SPLAT_INDEX_BITS, core/fusion/layout.h).
  static constexpr uint32_t kMaxCapacity = (1u << 26) - 1;

  // Preprocessing
  float depth_cutoff_m = 3.0f;         // EF: 3 m (-d)
  int bilateral_radius = 6;            // EF/KinFu: 6 px
  float bilateral_sigma_space_px = 4.5f;
  float bilateral_sigma_depth_m = 0.03f;
  // Which window taps the filter evaluates (kernels::BilateralConfig::lattice; EF: all, 1): 2
  // only those with du + dv even, 4 only those with du and dv even; the same Gaussians on a
  // lattice at a half or a quarter of the taps, for a cheaper preprocessing at the same accuracy
  // (docs/benchmarks.md). 4 halves the filter's cost on a CPU device again, but changes the
  // map and trajectory there (loops and 1-click on the 7-Scenes tests), so it is not the default.
  uint32_t bilateral_lattice = 2;

  // Tracking
  std::array<int, 3> icp_iterations{10, 5, 4};  // EF: levels 0 (finest), 1, 2
  // The finest level's ICP and photometric rows at the pixels with u + v even only, each
  // weighted twice, when it has at least this many pixels (EF: every pixel, i.e. a huge value).
  // Half the rows of a full-size frame are still far more than 6 unknowns need, and tracking
  // gets cheaper; smaller images keep every row, as their rows are few and cheap (thinned, the
  // small LoopRoom loop closure moved; docs/benchmarks.md has both). Inliers are counted as
  // pixels (twice the rows) for the lost-frame tests.
  int icp_checkerboard_min_pixels = 200000;
  float icp_dist_threshold_m = 0.10f;           // EF: 0.10 m
  float icp_angle_threshold_deg = 20.0f;        // EF: sin(20 deg)
  // ICP row weights (EF: none): inverse variance of sigma(z) = a + b (z - 0.4)^2 and a Huber
  // kernel on r / sigma(z). a is the Kinect's axial noise (Nguyen et al. 2012); b is larger than
  // theirs because a frame-to-model residual at range also carries the model's and the depth
  // calibration's error, which a real log's ATE shows. Much larger values weigh a room's far
  // walls too little (the synthetic LoopRoom loop then tracks worse). docs/benchmarks.md has the
  // sweep.
  float icp_sigma_a = 0.0012f, icp_sigma_b = 0.006f, icp_huber_k = 2.0f;
  // Photometric term, frame-to-model against the predicted surfel colours. Rows are in units of
  // ICP rows (residual / noise sigma, Huber-weighted); EF weighs ICP 10 in the residual (-i 10),
  // i.e. RGB rows 1/100 of ICP rows in the normal equations. 0 turns the term off.
  float rgb_weight = 0.01f;
  float intensity_sigma = 0.03f;   // intensity noise in [0, 1] units
  // The photometric term uses the predicted pixels whose model intensity gradient reaches this,
  // in grey levels (0-255) per pixel, finest level first; 0: every predicted pixel (EF:
  // minimumGradientMagnitudes 5, 3, 1, tested on the current image at the projected pixel).
  // Flat pixels add little to the system; skipping them at the finest level (where a minority
  // of a real frame's pixels are textured) makes tracking cheaper at the same accuracy. The
  // coarse levels cost little and keep every pixel: thinned like EF's, the LoopRoom loop
  // closure lost accuracy (docs/benchmarks.md).
  std::array<float, 3> rgb_min_gradient{3.0f, 0.0f, 0.0f};
  // A level stops when |t| (m) and |w| (rad) of a step fall below this (EF: no early stop, every
  // iteration runs). 1 mm / 1 mrad is below the depth noise, and the step that falls below it is
  // still applied; most frames then need far fewer finest-level steps at the same accuracy
  // (docs/benchmarks.md). The LoopRoom scenario keeps 1e-4 (useLoopRoomSettings).
  float icp_min_step = 1e-3f;
  // Workgroups of the tracker's terms pass, i.e. partial systems per iteration (each loops over
  // its share of pixels); 0 = the device's reduction default (kernels::reduceGroups: few on a
  // CPU device, where a workgroup costs, many on a GPU). Sums are reproducible for a fixed value.
  uint32_t track_groups = 0;
  // Lost when the finest level has fewer inliers than this fraction of valid pixels, a larger
  // RMSE, an ill-conditioned system or a jump beyond the motion limits (EF reports tracking
  // failure from its ICP error and inlier count the same way).
  float lost_min_inlier_fraction = 0.2f;
  float lost_max_rmse_m = 0.02f;
  float lost_max_condition = 1e6f;
  float lost_max_translation_m = 0.3f;
  float lost_max_rotation_deg = 30.0f;

  // Model prediction
  // Half-size cap of a splat's pixel square (EF renders whole discs). Surfels are created one
  // per pixel with a radius of 1.41 px / cos(view angle), so a 3x3 square still covers every
  // pixel several times over in the view they came from, and fusion's association searches 3x3
  // pixels of the index map besides. Against 2 (5x5) the index splat is much cheaper, with the
  // same ATE and slightly fewer surfels (docs/benchmarks.md). The LoopRoom scenario keeps 2
  // (useLoopRoomSettings).
  float max_splat_px = 1.0f;
  // Discs whose ray depths at a pixel agree to about this relative precision (coplanar surfels)
  // compete by how close their centre projects to the pixel (EF: depth test only); the splat key
  // drops the depth's low float bits, so the bin is the nearest power of two (1e-4 -> 2^-13).
  // Larger values pick discs behind the surface and bias ICP.
  float splat_depth_tolerance = 1e-4f;

  // Fusion
  float confidence_threshold = 10.0f;  // EF: 10 (-c): stable surfels
  uint32_t active_window = 200;        // EF: timeDelta 200 frames (-t)
  uint32_t unstable_window = 20;       // EF: 20: unstable surfels not updated for longer are removed
  float fuse_depth_window_m = 0.05f;   // association along the ray
  float fuse_angle_threshold_deg = 45.0f;  // EF: 30 deg; noisy far normals need more
  uint32_t capacity = 4000000;         // surfels (EF: fixed 3072 x 3072 = 9.4 M); at most 2^26
  // Tracking predicts surfels fused at least about twice: single-frame noise stays out of the
  // prediction while young geometry is already used. (ElasticFusion predicts with its
  // confidence threshold; with weights <= 1 per frame that starves a young map of surfels.)
  float prediction_min_confidence = 2.0f;
  uint32_t warmup_frames = 3;          // predict every surfel while the map is this young
  // The tracking prediction reuses fusion's splat at the same pose, refreshed with the fused
  // surfels and the frame's new ones (ModelPredictor::refresh), instead of splatting the map
  // again after fusion (EF: renders again, i.e. false). A splat is the dearest pass after
  // tracking; docs/fusion.md says what the two differ in, docs/benchmarks.md what it saves.
  bool reuse_fusion_splat = true;
  // Submissions (GPU round trips) per fused frame, docs/fusion.md "Submissions": 3 waits for
  // the new surfels' count before recording cleanup; 2 records cleanup with fusion, over the
  // largest size the map can have reached (compacting up to a frame's pixels more), and reads
  // both counts after one wait. 0: 2 on a GPU, 3 on a CPU device (where the longer compaction
  // costs more than the wait).
  uint32_t frame_submissions = 0;

  // Loop closure and relocalisation (docs/fusion.md "Loop closure"). Surfels not updated
  // within active_window frames form the inactive model.
  bool loop_closure = true;    // EF: on (closeLoops)
  bool relocalisation = true;  // EF: off by default (-rl); lost frames try the fern keyframes
  // A model-to-model registration (active view against the inactive view) is accepted when it
  // has at least loop_min_inlier_fraction of the smaller view's pixels as ICP inliers (EF:
  // icpCountThresh 35000 inliers, 11 % of 640x480, a third of a revisit's usual overlap), an
  // RMSE below loop_max_rmse_m (EF: icpErrThresh 5e-5 of its own error measure) and a relative
  // pose covariance (relativePoseCovariance, loop_closure.h: (J^T W J)^-1 per mean information
  // of a direction) below loop_max_covariance. EF gates (J^T J)^-1 at covThresh 1e-5 on its
  // unweighted system with ICP rows weighted 100, about 12-35 in these units. The absolute
  // covariance gated before shrank with the pixel count and grew with range through the noise
  // weights, so every real revisit failed it; real revisits and a degenerate sliver of overlap
  // lie far apart in the relative one (docs/fusion.md, "Why real revisits were refused").
  // Loop checks (local, then global) run on every n-th tracked frame (EF: every frame). Each check
  // predicts the inactive model over the whole map and, with enough of it in view, registers the
  // active view against it; a revisit lasts many frames, so checking every few loses little.
  uint32_t loop_check_interval = 1;
  float loop_min_inlier_fraction = 0.25f;
  float loop_max_rmse_m = 0.01f;
  float loop_max_covariance = 100.0f;
  float loop_min_inactive_fraction = 0.3f;  // a real revisit: the inactive view covers this much of the image
  // Smaller corrections only reactivate the inactive surfels (the models already agree).
  float loop_min_correction_m = 0.002f;
  float loop_min_correction_deg = 0.2f;
  float loop_max_constraint_error_m = 0.02f;  // a deformation missing its constraints is not applied
  int loop_constraint_grid = 32;  // constraints sampled on a 32 x 24 pixel grid (EF: a grid too)
  // A fern keyframe at most this dissimilar is a global loop / relocalisation candidate (EF:
  // fernThresh 0.3095, the same threshold that adds keyframes).
  float fern_match_dissimilarity = 0.3095f;
  FernConfig ferns;
  DeformationConfig deformation;
};

// The settings synth::LoopRoom is fused with, by the loop-closure test and `vklabel bench loop`:
// a short sequence (the start is inactive after a third of the turn) and a fast turn (4 degrees
// per frame at 90 frames), whose young, low-confidence surfels at the leading edge of every view
// tracking needs; weaker tracking, so it drifts (and runs faster on lavapipe). A surface is in
// view for too few frames to reach the stable confidence, so unstable surfels are kept for the
// whole sequence: otherwise the start would be gone when the loop comes back to it.
inline void useLoopRoomSettings(FusionConfig& c) {
  c.active_window = 30;
  c.unstable_window = 200;
  c.prediction_min_confidence = 0.5f;
  c.lost_min_inlier_fraction = 0.1f;
  c.icp_iterations = {4, 3, 2};
  // With 1e-3 its tracking drifted as much, but the loop closure landed elsewhere, short of the
  // test's ATE bar (docs/benchmarks.md).
  c.icp_min_step = 1e-4f;
  // With 1 its loop closure also landed elsewhere on the test's noise draw (docs/benchmarks.md).
  c.max_splat_px = 2.0f;
}

// Low bits of a positive float's 23-bit mantissa that leave relative steps of about `tolerance`
// (predict_splat.comp's depth key; 0 keeps the whole float).
uint32_t splatDepthDropBits(float tolerance);

// Parameters by member name ("icp_huber_k", "icp_iterations_0", "deformation_w_con", ...), for
// `vklabel fuse --set NAME=VALUE`: the names, the value as text, and NAME=VALUE assignment
// (throws on an unknown name or a malformed value).
std::vector<std::string> parameterNames();
std::string parameterValue(const FusionConfig& config, const std::string& name);
void setParameter(FusionConfig& config, const std::string& assignment);

}  // namespace vklabel::fusion
