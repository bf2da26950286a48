// GPU layouts of core/render (label rasteriser, shaded RGB-D renderer), shared by C++ and GLSL.
#ifndef VKLABEL_RENDER_LAYOUT_H
#define VKLABEL_RENDER_LAYOUT_H

#include "shaders/common.h"

#ifdef __cplusplus
namespace vklabel::render::layout {
using uint = uint32_t;
#endif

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

#ifdef __cplusplus
static_assert(sizeof(ShadedDrawParams) == 128);  // the minimum maxPushConstantsSize
static_assert(sizeof(LabelDrawParams) == 116);
static_assert(sizeof(LabelRasterParams) == 60);
static_assert(sizeof(LabelFinishParams) == 36);
}  // namespace vklabel::render::layout
#endif
#endif
