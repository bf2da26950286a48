// Layouts shared by C++ and GLSL: push-constant blocks, specialization-constant ids and binding
// numbers. Only 32-bit scalars here (no bare vec3), so std430/push-constant layout equals the C++
// layout; the C++ side static_asserts the sizes.
#ifndef VKLABEL_HOST_DEVICE_H
#define VKLABEL_HOST_DEVICE_H

#ifdef __cplusplus
#include <cstdint>
namespace vklabel::gpu::layout {
using uint = uint32_t;
#define VKL_STRUCT(name) struct name
#else
#define VKL_STRUCT(name) struct name
#endif

// Specialization constant ids.
#define VKL_SPEC_WORKGROUP_X 0
#define VKL_SPEC_WORKGROUP_Y 1
#define VKL_SPEC_VARIANT 2
#define VKL_SPEC_BILATERAL_RUN 3  // pixels per invocation of bilateral.comp (kernels::BilateralFilter)
#define VKL_SPEC_BILATERAL_RADIUS 4  // its window half-size: constant, so the window loops unroll
#define VKL_SPEC_BILATERAL_CHECKERBOARD 5  // 1: only the window taps with du + dv even

// Per-pixel rows for the normal-equation reduction: J[6], residual, weight (0 = no data).
#define VKL_ROW_FLOATS 8
// Reduction output per group: 21 upper-triangular JtJ + 6 Jtr, then sum(w r^2) and count of the
// primary term (ICP), then the same two of the secondary term (photometric; 0 for plain rows).
#define VKL_REDUCE_VALUES 31
#define VKL_REDUCE_STRIDE 32
#define VKL_REDUCE_MAX_GROUPS 128  // partial systems of a reduction's first pass (kernels::reduceGroups)

// Stream compaction: a workgroup of VKL_COMPACT_THREADS threads handles a block of
// VKL_COMPACT_THREADS x (elements per thread, a specialisation constant: StreamCompaction).
#define VKL_COMPACT_THREADS 256
#define VKL_SPEC_COMPACT_PER_THREAD 3

// Pyramid variants (VKL_SPEC_VARIANT).
#define VKL_PYRAMID_DEPTH 0      // edge-aware: skips neighbours beyond 3 sigma of the centre depth
#define VKL_PYRAMID_INTENSITY 1  // plain 5x5 Gaussian

// Compaction passes (VKL_SPEC_VARIANT).
#define VKL_COMPACT_COUNT 0
#define VKL_COMPACT_SCAN 1
#define VKL_COMPACT_SCATTER 2

VKL_STRUCT(BilateralParams) {
  uint width;
  uint height;
  float inv_2sigma_s2;   // 1 / (2 sigma_space^2), pixels^-2
  float inv_2sigma_d2;   // 1 / (2 sigma_depth^2), metres^-2
  float depth_min;       // metres; outside [min, max] -> 0 (invalid)
  float depth_max;
};

VKL_STRUCT(PyramidParams) {
  uint in_width;
  uint in_height;
  uint out_width;
  uint out_height;
  float max_depth_diff;  // metres (3 sigma_depth); depth variant only
};

VKL_STRUCT(VertexNormalParams) {
  uint width;
  uint height;
  float fx;
  float fy;
  float cx;
  float cy;
};

VKL_STRUCT(ReduceParams) {
  uint count;   // rows (pass 0) or partials (pass 1)
  uint groups;  // workgroups of pass 0
};

VKL_STRUCT(ImageParams) {
  uint width;
  uint height;
};

VKL_STRUCT(CompactParams) {
  uint count;   // elements
  uint blocks;  // ceil(count / block size)
};

// ---- label rasteriser (core/render/label_renderer.*) ----
// Per-object statistics written by the finish/stats passes (uints, see LabelStat*).
#define VKL_LABEL_STAT_COUNT_ALL 0        // amodal pixels on the enlarged canvas (BOP px_count_all)
#define VKL_LABEL_STAT_COUNT_IMAGE 1      // amodal pixels inside the image
#define VKL_LABEL_STAT_COUNT_VALID 2      // ... of which the sensor depth is valid (px_count_valid)
#define VKL_LABEL_STAT_COUNT_VISIB 3      // visible pixels (px_count_visib)
#define VKL_LABEL_STAT_OBJ_BOX 4          // min x, min y, max x, max y on the canvas (4 values)
#define VKL_LABEL_STAT_VIS_BOX 8          // same for the visible mask, image coordinates
#define VKL_LABEL_STATS 16                // stride per object
#define VKL_LABEL_DEPTH_EMPTY 0x7f800000u // +inf as uint: no surface

VKL_STRUCT(LabelDrawParams) {
  float T_camera_object[16];  // column-major
  float fx;
  float fy;
  float cx;  // principal point in canvas pixels (image cx + margin)
  float cy;
  uint canvas_width;
  uint canvas_height;
  uint margin_x;  // image origin on the canvas
  uint margin_y;
  uint image_width;
  uint image_height;
  uint object_slot;  // index of this object within the frame (0..objects-1)
  float near_m;
  uint object_id;    // class id | instance id << 16 (labels + depth mode)
};

// Compute rasteriser (label_raster.comp): one dispatch per object, a workgroup per work item.
// VKL_SPEC_VARIANT: 1 for the clusters the near plane may cut (their triangles are clipped),
// 0 for those wholly in front of it.
VKL_STRUCT(LabelRasterParams) {
  float fx;
  float fy;
  float cx;
  float cy;
  float inv_fx;  // 1 / fx
  float inv_fy;
  uint image_width;
  uint image_height;
  float near_m;
  uint object;          // pose of frame f: T_camera_object[f * objects + object]
  uint objects;
  uint object_id;       // class id | instance id << 16
  uint triangle_count;
  uint cull_back_faces; // 1: skip back faces (closed, outward-wound mesh)
  uint work_first;      // this object's first work item (cluster | frame << 22)
};

VKL_STRUCT(LabelFinishParams) {
  uint image_width;
  uint image_height;
  uint canvas_width;
  uint canvas_height;
  uint margin_x;
  uint margin_y;
  uint objects;
  uint has_sensor;       // 1: BOP visibility test against sensor depth; 0: nearest object only
  float delta_m;         // BOP visibility tolerance (default 0.015)
};

// ---- shaded RGB-D rendering for synthetic logs (core/render/scene_renderer.*) ----
// Interleaved vertex: position xyz, normal xyz, uv, colour rgb (11 floats).
#define VKL_SHADED_VERTEX_FLOATS 11

VKL_STRUCT(ShadedDrawParams) {
  float T_camera_object[16];  // column-major
  float fx;
  float fy;
  float cx;
  float cy;
  uint width;
  uint height;
  uint texture_offset;  // first texel in the texture buffer (RGBA8 packed in uints)
  uint texture_width;   // 0 = no texture
  uint texture_height;
  uint instance_id;
  uint use_vertex_color;
  float near_m;
  uint diffuse_rgba8;  // packed like unpackUnorm4x8
  float light_x;  // light direction in the camera frame (towards the light), unit
  float light_y;
  float light_z;
};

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

#define VKL_EMPTY_KEY 0xffffffffu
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

// ---- loop closure (core/fusion/loop_closure.*, deformation_graph.*) ----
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
static_assert(sizeof(ReactivateParams) == 88);
static_assert(sizeof(ViewTransformParams) == 64);
static_assert(sizeof(PredictParams) == 112);
static_assert(sizeof(TrackParams) == 112);
static_assert(sizeof(TrackSelectParams) == 16);
static_assert(sizeof(TrackState) == 192);
static_assert(sizeof(FuseParams) == 112);
static_assert(sizeof(ShadedDrawParams) == 128);  // the minimum maxPushConstantsSize
static_assert(sizeof(LabelDrawParams) == 116);
static_assert(sizeof(LabelRasterParams) == 60);
static_assert(sizeof(LabelFinishParams) == 36);
static_assert(sizeof(BilateralParams) == 24);
static_assert(sizeof(PyramidParams) == 20);
static_assert(sizeof(VertexNormalParams) == 24);
static_assert(sizeof(ReduceParams) == 8);
static_assert(sizeof(ImageParams) == 8);
static_assert(sizeof(CompactParams) == 8);
static_assert(sizeof(PredictRefreshParams) == 12);
}  // namespace vklabel::gpu::layout
#endif
#undef VKL_STRUCT
#endif
