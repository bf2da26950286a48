#include "core/fusion/detail/pipeline_desc.h"

#include <cstring>

#include "core/fusion/layout.h"

namespace vklabel::fusion {

using gpu::BindingKind;

void packTransform(const Eigen::Isometry3d& T, float out[12]) {
  const Eigen::Matrix<float, 3, 4> M = T.matrix().topRows<3>().cast<float>();
  std::memcpy(out, M.data(), 12 * sizeof(float));
}

gpu::ComputePipelineDesc desc(const gpu::ShaderCode& shader, std::vector<BindingKind> bindings, uint32_t push,
                              uint32_t variant) {
  return {shader, std::move(bindings), push, {{VKL_SPEC_VARIANT, variant}}};
}

gpu::ComputePipelineDesc desc(const gpu::ShaderCode& shader, int buffers, uint32_t push, uint32_t variant) {
  return desc(shader, std::vector<BindingKind>(size_t(buffers), BindingKind::StorageBuffer), push, variant);
}

}  // namespace vklabel::fusion
