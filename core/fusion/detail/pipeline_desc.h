#pragma once
// Private to vklabel_fusion's sources (the stages and loop closure): how they describe their
// compute pipelines and hand poses to the shaders.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/gpu/pipeline.h"
#include "core/gpu/shader_code.h"

namespace vklabel::fusion {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// A rigid transform as the 3x4 column-major floats the shaders expect (fusion_common.glsl).
void packTransform(const Eigen::Isometry3d& T, float out[12]);
// A pipeline of `buffers` storage buffers; `variant` is the VKL_SPEC_VARIANT specialization constant.
gpu::ComputePipelineDesc desc(const gpu::ShaderCode& shader, int buffers, uint32_t push, uint32_t variant = 0);
// With the binding kinds spelled out (texel bindings for the gathers of hot kernels).
gpu::ComputePipelineDesc desc(const gpu::ShaderCode& shader, std::vector<gpu::BindingKind> bindings, uint32_t push,
                              uint32_t variant = 0);

}  // namespace vklabel::fusion
