// GPU layouts of core/fusion (surfels, prediction, tracking, fusion, loop closure), shared by C++
// and GLSL.
#ifndef VKLABEL_FUSION_LAYOUT_H
#define VKLABEL_FUSION_LAYOUT_H

#include "shaders/common.h"
#include "core/kernels/layout.h"

#ifdef __cplusplus
namespace vklabel::fusion::layout {
using uint = uint32_t;
using kernels::layout::CompactParams;
using kernels::layout::ImageParams;
using kernels::layout::PyramidParams;
using kernels::layout::ReduceParams;
#endif

// ---- surfel fusion (core/fusion/*) ----
// One surfel in 32 bytes (ElasticFusion keeps 48): position, confidence and radius as halves,
// octahedral normal, RGB8, creation and last-update frame.
VKL_STRUCT(Surfel) {
  float x;
  float y;
  float z;
  uint conf_radius;  // packHalf2x16(confidence, radius in metres)
  uint normal;       // octahedral encoding, packSnorm2x16
  uint color;        // RGB8 (+ 8 spare bits)
  uint init_time;    // frame index of creation
  uint last_seen;    // frame index of the last fusion
};

// The splat key's low word is (centre distance << VKL_SPLAT_INDEX_BITS) | surfel index (its high
// word the depth bin), which bounds the map capacity to 2^26 surfels.
#define VKL_SPLAT_INDEX_BITS 26

// Model prediction: splat surfels at a pose into per-pixel keys, then gather the maps.
// Rigid transforms in push constants are 3x4, column-major (R columns, then t): 12 floats.
VKL_STRUCT(PredictParams) {
  float T_camera_world[12];
  float fx;
  float fy;
  float cx;
  float cy;
  uint width;
  uint height;
  uint surfels;
  uint time;           // current frame index
  uint active_window;  // surfels updated within this many frames are active
  float min_conf;      // surfels below this confidence are not predicted
  float max_splat_px;  // largest splat half-size in pixels
  uint depth_drop_bits;  // low bits of the ray depth's float left out of the splat key (splatDepthDropBits)
  uint surfel_filter;  // VKL_PREDICT_ACTIVE / _INACTIVE / _ALL
  // With surfel_filter VKL_PREDICT_ACTIVE and mark_inactive 1, each inactive surfel of confidence
  // >= mark_min_conf whose splat box meets the image sets the bit of the VKL_COVERAGE_CELL_PX
  // cell of its (clamped) centre pixel (ModelPredictor::inactiveCoverageBound).
  uint mark_inactive;
  float mark_min_conf;
  uint cells_x;  // cells per row, ceil(width / VKL_COVERAGE_CELL_PX)
};
#define VKL_COVERAGE_CELL_PX 4u
// Which surfels a prediction splats (loop closure predicts the inactive model too).
#define VKL_PREDICT_ACTIVE 0u    // updated within active_window frames
#define VKL_PREDICT_INACTIVE 1u  // not updated for more than active_window frames
#define VKL_PREDICT_ALL 2u
// Horizontally adjacent pixels per invocation of fuse_associate.comp (Fuser: many on a CPU
// device, 1 on a GPU), a specialization constant.
#define VKL_SPEC_FUSE_RUN 3

// A decoded frame as uploaded (metres as float, RGB8 as 3 bytes a pixel) to raw depth with the
// cutoff applied, packed colour and the count of pixels with depth (frame_unpack.comp).
VKL_STRUCT(FrameUnpackParams) {
  uint pixels;
  uint run;        // consecutive pixels per invocation (many on a CPU device, 1 on a GPU)
  uint has_color;  // 0: colour written as 0
  float max_depth; // depth cutoff in metres; beyond it, at 0 and NaN the pixel has no depth
};

// The tracking prediction refreshed from fusion's index splat (predict_refresh.comp).
VKL_STRUCT(PredictRefreshParams) {
  uint pixels;
  uint first_new;  // the first surfel the frame created (its index before cleanup)
  float min_conf;  // surfels below this confidence (after fusion) are not predicted
};

// Joint ICP + photometric tracking at one pyramid level (track_terms.comp, track_solve.comp).
// The pose estimate lives on the GPU in TrackState, so all iterations of a frame run in one
// submission.
VKL_STRUCT(TrackParams) {
  float T_model_world[12];  // world -> prediction camera
  float fx;
  float fy;
  float cx;
  float cy;
  uint width;
  uint height;
  float dist_threshold;   // metres
  float cos_angle;        // normal agreement
  float rgb_weight;       // photometric rows relative to ICP rows (0: ICP only)
  float intensity_sigma;  // photometric noise, intensity units [0, 1]
  float min_step;         // converged when |t| (m) and |w| (rad) of the increment are below this
  uint groups;            // workgroups of the terms pass
  uint level_end;         // 1 on a level's last step: the solve clears `skip` for the next level
  uint rgb_count_slot;    // where the photometric pixels' compaction stored their count, or:
  uint checkerboard;  // 1: ICP and photometric rows at the pixels with u + v even only, each weighted twice
  uint level;         // the pyramid level (0: finest), where TrackState counts the step
};
#define VKL_RGB_ALL_PIXELS 0xffffffffu  // no list: the photometric term visits every pixel

// Photometric pixels of a model prediction level (track_select.comp).
VKL_STRUCT(TrackSelectParams) {
  uint width;
  uint height;
  float min_gradient;  // |grad I| per pixel, intensity units [0, 1]
  uint checkerboard;   // 1: only the pixels with x + y even (TrackParams::checkerboard)
};

// The tracker's GPU-resident state: the estimate and the last reduced system.
VKL_STRUCT(TrackState) {
  float T_world_camera[12];  // 3x4 column-major, current estimate
  uint skip;                 // 1: the rest of this pyramid level is skipped (converged / no solution)
  uint solves[3];            // increments applied per pyramid level (0: finest)
  float system[VKL_REDUCE_STRIDE];  // reduction of the last iteration that ran
};

// Fusion: data association, update, new surfels, cleanup.
VKL_STRUCT(FuseParams) {
  float T_world_camera[12];
  float fx;
  float fy;
  float cx;
  float cy;
  uint width;
  uint height;
  uint surfels;
  uint time;
  float depth_window;      // association tolerance along the ray, metres
  float cos_angle;         // association normal agreement
  float conf_threshold;    // stable surfels
  uint unstable_window;    // unstable surfels not updated for longer are removed
  uint capacity;
  uint active_window;
  float max_depth;
  uint count_slot;  // where the compaction stored the new-pixel count
};

// ---- loop closure (core/fusion/loop/loop_closure.*, deformation_graph.*) ----
// A deformation-graph node: v -> R (v - g) + g + t, normals by R^-T. Matrices column-major.
VKL_STRUCT(DeformNode) {
  float R[9];
  float R_inv_t[9];
  float g[3];
  float t[3];
};
// The nodes deforming one surfel and their weights (sum 1).
VKL_STRUCT(SurfelNodes) {
  uint node[4];
  float weight[4];
};
VKL_STRUCT(DeformParams) {
  uint count;  // surfels
  uint pad0;
};
// A node's position and creation frame, for choosing each surfel's nodes on the GPU.
VKL_STRUCT(NodePoint) {
  float x;
  float y;
  float z;
  uint time;
};
VKL_STRUCT(NodeWeightParams) {
  uint surfels;
  uint nodes;       // sorted by time
  uint candidates;  // nodes nearest in time searched (<= nodes)
  uint pad0;
};
// Deformation-graph nodes sampled from the map (graph_node_sample.comp): node k is the surfel
// of rank ranks[k] in (creation time, position) order.
VKL_STRUCT(NodeSampleParams) {
  uint surfels;
  uint nodes;
};
// The surfels under a grid of pixels of the two loop views' index maps (graph_constraint_gather.comp).
VKL_STRUCT(ConstraintGatherParams) {
  uint width;    // of the index maps
  uint step;     // grid spacing in pixels; the first cell centre at step / 2
  uint columns;  // cells per row
  uint cells;    // columns x rows
  uint surfels;
  uint pad0;
};
// Reactivation: inactive surfels on the surface of a registered view become active again.
VKL_STRUCT(ReactivateParams) {
  float T_camera_world[12];
  float fx;
  float fy;
  float cx;
  float cy;
  uint width;
  uint height;
  uint surfels;
  uint time;          // the new last-seen frame
  float depth_window; // metres along the ray from the view's surface
  uint pad0;
};
// A model prediction (world frame) re-expressed in its camera frame, as a tracker input.
VKL_STRUCT(ViewTransformParams) {
  float T_camera_world[12];
  uint width;
  uint height;
  uint copy_color;  // level 0: copy the colour too
  uint pad0;
};

#ifdef __cplusplus
static_assert(sizeof(Surfel) == 32);
static_assert(sizeof(DeformNode) == 96);
static_assert(sizeof(SurfelNodes) == 32);
static_assert(sizeof(DeformParams) == 8);
static_assert(sizeof(NodePoint) == 16);
static_assert(sizeof(NodeWeightParams) == 16);
static_assert(sizeof(NodeSampleParams) == 8);
static_assert(sizeof(ConstraintGatherParams) == 24);
static_assert(sizeof(ReactivateParams) == 88);
static_assert(sizeof(ViewTransformParams) == 64);
static_assert(sizeof(PredictParams) == 112);
static_assert(sizeof(TrackParams) == 112);
static_assert(sizeof(TrackSelectParams) == 16);
static_assert(sizeof(TrackState) == 192);
static_assert(sizeof(FuseParams) == 112);
static_assert(sizeof(PredictRefreshParams) == 12);
static_assert(sizeof(FrameUnpackParams) == 16);
}  // namespace vklabel::fusion::layout
#endif
#endif
