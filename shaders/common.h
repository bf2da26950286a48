// What every module's GPU layout header shares with GLSL: the struct macro and the
// specialization-constant ids that the GPU layer itself reads. Only 32-bit scalars in shared
// structs (no bare vec3), so std430/push-constant layout equals the C++ layout; each module's
// layout.h static_asserts its sizes.
#ifndef VKLABEL_SHADERS_COMMON_H
#define VKLABEL_SHADERS_COMMON_H

#ifdef __cplusplus
#include <cstdint>
#ifndef VKL_STRUCT
#define VKL_STRUCT(name) struct name
#endif
#else
#define VKL_STRUCT(name) struct name
#endif

// Specialization constant ids 0-2, for every kernel (gpu::ComputePipeline profiles variants).
#define VKL_SPEC_WORKGROUP_X 0
#define VKL_SPEC_WORKGROUP_Y 1
#define VKL_SPEC_VARIANT 2

#endif
