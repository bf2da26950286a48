#pragma once
// Compute pipelines from embedded SPIR-V (each module's shaders are compiled at build time into
// named ShaderCode constants, see cmake/EmbedShaders.cmake). Resources are bound with push descriptors at dispatch time, so a
// pipeline is just layout + code; kernel variants come from specialization constants.
#include <vulkan/vulkan.h>

#include <bit>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

#include "core/gpu/buffer.h"
#include "core/gpu/context.h"
#include "core/gpu/image.h"
#include "core/gpu/shader_code.h"

namespace vklabel::gpu {

// Texel*: a storage buffer read through a uniform texel buffer view of it (GLSL `samplerBuffer` /
// `usamplerBuffer` with texelFetch) of 32-bit floats, vec4s, uints or uvec4s. Same data, but lavapipe
// fetches texels with vector code, while a storage-buffer load at a per-invocation index is a
// branchy loop over the SIMD lanes: use it for gathers in hot CPU-device kernels.
enum class BindingKind { StorageBuffer, StorageImage, TexelFloat, TexelVec4, TexelUint, TexelUvec4 };

struct SpecConstant {
  uint32_t id;
  uint32_t value;  // 32-bit payload; floats via SpecConstant::f()
  static SpecConstant f(uint32_t id, float v) { return {id, std::bit_cast<uint32_t>(v)}; }
};

struct ComputePipelineDesc {
  ShaderCode shader;                  // e.g. kernels::shaders::bilateral_comp
  std::vector<BindingKind> bindings;  // binding i of set 0
  uint32_t push_constant_bytes = 0;
  std::vector<SpecConstant> spec_constants;
};

// One resource for a binding: a buffer (whole range) or a storage image (GENERAL layout).
struct Resource {
  VkBuffer buffer = VK_NULL_HANDLE;
  const RawBuffer* raw = nullptr;  // for texel views
  VkImageView view = VK_NULL_HANDLE;
  template <typename T>
  Resource(const Buffer<T>& b) : buffer(b.handle()), raw(&b.raw()) {}  // NOLINT: implicit by design
  Resource(const RawBuffer& b) : buffer(b.handle()), raw(&b) {}        // NOLINT
  Resource(const Image2D& i) : view(i.view()) {}        // NOLINT
};

class ComputePipeline {
 public:
  ComputePipeline() = default;
  ComputePipeline(const Context& ctx, const ComputePipelineDesc& desc);
  ~ComputePipeline();
  ComputePipeline(ComputePipeline&& o) noexcept { *this = std::move(o); }
  ComputePipeline& operator=(ComputePipeline&& o) noexcept;
  ComputePipeline(const ComputePipeline&) = delete;
  ComputePipeline& operator=(const ComputePipeline&) = delete;

  // Binds, pushes descriptors and constants, dispatches `groups`. The caller places barriers.
  void dispatch(VkCommandBuffer cmd, std::initializer_list<Resource> resources, const void* push,
                uint32_t push_bytes, uint32_t gx, uint32_t gy = 1, uint32_t gz = 1) const;
  template <typename P>
  void dispatch(VkCommandBuffer cmd, std::initializer_list<Resource> resources, const P& push, uint32_t gx,
                uint32_t gy = 1, uint32_t gz = 1) const {
    dispatch(cmd, resources, &push, sizeof(P), gx, gy, gz);
  }
  // The same with the group counts read by the device from `args` at `offset` (three uints,
  // VkDispatchIndirectCommand; the buffer needs VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT): a kernel
  // can size (or, with 0, cancel) a later dispatch of the same submission.
  template <typename P>
  void dispatchIndirect(VkCommandBuffer cmd, std::initializer_list<Resource> resources, const P& push,
                        const RawBuffer& args, VkDeviceSize offset = 0) const {
    bind(cmd, resources, &push, sizeof(P));
    recordIndirect(cmd, args, offset);
  }
  void dispatchIndirect(VkCommandBuffer cmd, std::initializer_list<Resource> resources, const RawBuffer& args,
                        VkDeviceSize offset = 0) const {
    bind(cmd, resources, nullptr, 0);
    recordIndirect(cmd, args, offset);
  }
  const std::string& name() const { return name_; }

 private:
  void bind(VkCommandBuffer cmd, std::initializer_list<Resource> resources, const void* push,
            uint32_t push_bytes) const;
  void recordIndirect(VkCommandBuffer cmd, const RawBuffer& args, VkDeviceSize offset) const;
  template <typename Record>
  void timed(VkCommandBuffer cmd, Record record) const;  // between the attached profiler's marks
  const Context* ctx_ = nullptr;
  std::string name_;
  std::string profile_name_;  // name_ and its variant (VKL_SPEC_VARIANT), for kernel profiling
  std::vector<BindingKind> bindings_;
  uint32_t push_bytes_ = 0;
  VkDescriptorSetLayout set_layout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  void release();
};

namespace detail {
// Shared by compute and graphics pipelines: a push-descriptor set layout over `bindings`, and
// the per-draw/dispatch descriptor push.
VkDescriptorSetLayout createPushSetLayout(const Context& ctx, const std::vector<BindingKind>& bindings,
                                          VkShaderStageFlags stages);
// The push-descriptor set layout over `bindings` and a pipeline layout with it and `push_bytes`
// of push constants for `stages` (checked against the device limit), for compute and graphics
// pipelines alike. Writes each handle as soon as it exists, so a caller's clean-up after a throw
// destroys what was made.
void createPushLayout(const Context& ctx, const std::string& name, const std::vector<BindingKind>& bindings,
                      VkShaderStageFlags stages, uint32_t push_bytes, VkDescriptorSetLayout& set_layout,
                      VkPipelineLayout& layout);
void pushDescriptors(const Context& ctx, VkCommandBuffer cmd, VkPipelineBindPoint point, VkPipelineLayout layout,
                     const std::vector<BindingKind>& bindings, std::initializer_list<Resource> resources,
                     const std::string& name);
struct Specialization {
  std::vector<VkSpecializationMapEntry> entries;
  std::vector<uint32_t> values;
  VkSpecializationInfo info{};
  explicit Specialization(const std::vector<SpecConstant>& constants);
  const VkSpecializationInfo* get() const { return entries.empty() ? nullptr : &info; }
};
VkShaderModule createShaderModule(const Context& ctx, const ShaderCode& code);
}  // namespace detail

inline uint32_t divUp(uint32_t n, uint32_t d) { return (n + d - 1) / d; }

}  // namespace vklabel::gpu
