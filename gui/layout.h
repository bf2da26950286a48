// Layouts of the annotation GUI's view renderer (gui/view_renderer.cpp), shared by C++ and GLSL.
// Only 32-bit scalars, so std430 and push-constant layouts equal the C++ layout.
#ifndef VKLABEL_VIEW_LAYOUT_H
#define VKLABEL_VIEW_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>
namespace vklabel::gui::layout {
using uint = uint32_t;
#endif

// Surfel colouring (ViewParams::mode).
#define VKL_VIEW_COLOR 0
#define VKL_VIEW_NORMALS 1
#define VKL_VIEW_CONFIDENCE 2

// Confidence colouring, against the confidence C of stable surfels (ViewParams::stable_confidence,
// ElasticFusion's threshold, `vklabel fuse --confidence`): unstable surfels on a blue ramp from
// VKL_CONF_LOW at 0 to VKL_CONF_UNSTABLE at C, stable ones on a yellow-to-red ramp from
// VKL_CONF_STABLE at C to VKL_CONF_HIGH at VKL_CONF_TOP x C and above, so the jump from light blue
// to yellow marks the threshold. Colours as r, g, b lists for vec3(...) and C++ constructors.
#define VKL_CONF_LOW 0.10f, 0.12f, 0.45f
#define VKL_CONF_UNSTABLE 0.45f, 0.75f, 1.00f
#define VKL_CONF_STABLE 1.00f, 0.90f, 0.20f
#define VKL_CONF_HIGH 0.80f, 0.10f, 0.10f
#define VKL_CONF_TOP 4.0f

// Pick target (RGBA32F): xyz = the surface point in the view's world frame, w = what was hit.
#define VKL_PICK_NONE 0
#define VKL_PICK_MAP 1
#define VKL_PICK_MESH0 2  // mesh draw k writes VKL_PICK_MESH0 + k

// The camera of one view: a storage buffer (binding 0) for the mesh and marker draws, in the push
// constants of the splat and resolve passes (ViewMapParams). Pinhole with pixel centres at
// integers (docs/conventions.md), camera x right, y down, z forward.
struct ViewParams {
  float T_camera_world[16];  // column-major
  float fx, fy, cx, cy;
  float width, height, near_m, far_m;
  uint mode;
  float stable_confidence;  // VKL_VIEW_CONFIDENCE
  uint pad0, pad1;
};

// One surfel (binding 0 of the splat and resolve passes, read as 3 uvec4 texels).
struct ViewSurfel {
  float px, py, pz, radius;       // world, metres
  float nx, ny, nz, confidence;   // unit normal; the map's confidence (0 when it has none)
  uint rgba;                      // 8-bit RGBA, R in the low byte
  uint pad0, pad1, pad2;
};

// Push constants of the splat and resolve passes, which run once per surfel or pixel: in push
// constants the camera is read once per group of invocations on CPU Vulkan (lavapipe), where a
// storage-buffer read costs a load per invocation even at a constant offset.
struct ViewMapParams {
  ViewParams view;
  uint surfel_count;
  float max_radius_px;
};

// Push constants of a mesh, marker or line draw.
struct ViewDrawParams {
  float T_world_object[16];  // column-major
  float r, g, b, a;          // colour; a < 1 = semi-transparent (selection)
  uint pick_id;              // written to the pick target's w (meshes)
  float size_px;             // marker radius / line width in pixels (markers, lines)
  uint pad0, pad1;
};

#ifdef __cplusplus
static_assert(sizeof(ViewParams) == 112);
static_assert(sizeof(ViewSurfel) == 48);
static_assert(sizeof(ViewDrawParams) == 96);
static_assert(sizeof(ViewMapParams) == 120);  // within the 128 bytes every device allows
}  // namespace vklabel::gui::layout
#endif
#endif
