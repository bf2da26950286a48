#include "core/kernels/reduction.h"

#include "core/kernels/layout.h"
#include "core/kernels/shaders.h"

namespace vklabel::kernels {

namespace L = kernels::layout;
using gpu::BindingKind;

namespace {
constexpr uint32_t kReduceThreads = 256;

gpu::ComputePipelineDesc reduceDesc(uint32_t variant) {
  return {shaders::reduce_comp,
          {BindingKind::TexelFloat, BindingKind::StorageBuffer},
          sizeof(L::ReduceParams),
          {{VKL_SPEC_WORKGROUP_X, kReduceThreads}, {VKL_SPEC_VARIANT, variant}}};
}

gpu::ComputePipelineDesc compactDesc(uint32_t pass, uint32_t per_thread) {
  return {shaders::compact_comp,
          {BindingKind::TexelUint, BindingKind::StorageBuffer, BindingKind::StorageBuffer},
          sizeof(L::CompactParams),
          {{VKL_SPEC_VARIANT, pass}, {VKL_SPEC_COMPACT_PER_THREAD, per_thread}}};
}

void requireSubgroupArithmetic(const gpu::Context& ctx) {
  VkPhysicalDeviceSubgroupProperties sg{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &sg;
  vkGetPhysicalDeviceProperties2(ctx.physicalDevice(), &props);
  VKL_CHECK((sg.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) &&
            (sg.supportedOperations & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT) && sg.subgroupSize >= 4)
      << "device '" << ctx.info().name << "' lacks subgroup arithmetic in compute shaders (needed by reductions)";
}
}  // namespace

uint32_t reduceGroups(const gpu::Context& ctx) {
  return ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 4u : VKL_REDUCE_MAX_GROUPS;
}

NormalEquationReducer::NormalEquationReducer(const gpu::Context& ctx)
    : ctx_(ctx), groups_(reduceGroups(ctx)), partials_(ctx, size_t(groups_) * VKL_REDUCE_STRIDE) {
  requireSubgroupArithmetic(ctx);
  rows_pass_ = gpu::ComputePipeline(ctx, reduceDesc(0));
  final_pass_ = gpu::ComputePipeline(ctx, reduceDesc(1));
}

void NormalEquationReducer::record(VkCommandBuffer cmd, const gpu::Buffer<NormalEquationRow>& rows,
                                   uint32_t count, gpu::Buffer<float>& out) const {
  VKL_CHECK(rows.size() >= count) << "reduction over " << count << " rows of a buffer of " << rows.size();
  VKL_CHECK(out.size() >= VKL_REDUCE_STRIDE) << "reduction output needs " << VKL_REDUCE_STRIDE << " floats";
  rows_pass_.dispatch(cmd, {rows.raw(), partials_}, L::ReduceParams{count, groups_}, groups_);
  gpu::computeBarrier(cmd);
  final_pass_.dispatch(cmd, {partials_, out}, L::ReduceParams{groups_, 1}, 1);
  gpu::computeBarrier(cmd);
}

NormalEquations NormalEquationReducer::unpack(const std::vector<float>& v) {
  VKL_CHECK(v.size() >= VKL_REDUCE_VALUES) << "reduction result has " << v.size() << " values";
  NormalEquations ne;
  int k = 0;
  for (int a = 0; a < 6; ++a)
    for (int b = a; b < 6; ++b) {
      ne.JtJ(a, b) = v[k];
      ne.JtJ(b, a) = v[k];
      ++k;
    }
  for (int a = 0; a < 6; ++a) ne.Jtr(a) = v[21 + a];
  ne.weighted_residual_sq = v[27];
  ne.count = uint64_t(v[28] + 0.5f);
  ne.secondary_residual_sq = v[29];
  ne.secondary_count = uint64_t(v[30] + 0.5f);
  return ne;
}

StreamCompaction::StreamCompaction(const gpu::Context& ctx)
    : ctx_(ctx), per_thread_(ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 128u : 4u) {
  requireSubgroupArithmetic(ctx);
  count_ = gpu::ComputePipeline(ctx, compactDesc(VKL_COMPACT_COUNT, per_thread_));
  scan_ = gpu::ComputePipeline(ctx, compactDesc(VKL_COMPACT_SCAN, per_thread_));
  scatter_ = gpu::ComputePipeline(ctx, compactDesc(VKL_COMPACT_SCATTER, per_thread_));
}

uint32_t StreamCompaction::blocks(uint32_t count) const { return gpu::divUp(count, VKL_COMPACT_THREADS * per_thread_); }

void StreamCompaction::record(VkCommandBuffer cmd, const gpu::Buffer<uint32_t>& flags, uint32_t count,
                              gpu::Buffer<uint32_t>& block_sums, gpu::Buffer<uint32_t>& indices) const {
  const uint32_t nb = blocks(count);
  VKL_CHECK(flags.size() >= count && indices.size() >= count && block_sums.size() >= nb + 1)
      << "stream compaction buffers too small for " << count << " elements";
  const L::CompactParams p{count, nb};
  if (nb > 0) {
    count_.dispatch(cmd, {flags, block_sums, indices}, p, nb);
    gpu::computeBarrier(cmd);
  }
  scan_.dispatch(cmd, {flags, block_sums, indices}, p, 1);
  gpu::computeBarrier(cmd);
  if (nb > 0) {
    scatter_.dispatch(cmd, {flags, block_sums, indices}, p, nb);
    gpu::computeBarrier(cmd);
  }
}

std::vector<uint32_t> StreamCompaction::run(const std::vector<uint32_t>& flags) const {
  const uint32_t n = uint32_t(flags.size());
  gpu::Buffer<uint32_t> f(ctx_, n), sums(ctx_, blocks(n) + 1), idx(ctx_, n);
  f.upload(flags);
  ctx_.submitAndWait([&](VkCommandBuffer cmd) { record(cmd, f, n, sums, idx); });
  const uint32_t kept = sums.download(1, blocks(n))[0];
  return kept ? idx.download(kept) : std::vector<uint32_t>{};
}

KeyCounter::KeyCounter(const gpu::Context& ctx)
    : ctx_(ctx),
      pipeline_(ctx, {shaders::count_keys_comp,
                      {BindingKind::TexelUint, BindingKind::TexelUint, BindingKind::StorageBuffer},
                      sizeof(L::ReduceParams)}),
      counts_(ctx, 2, 0, gpu::Memory::HostVisible) {
  requireSubgroupArithmetic(ctx);
}

void KeyCounter::record(VkCommandBuffer cmd, const gpu::Buffer<uint32_t>& a, const gpu::Buffer<uint32_t>& b,
                        uint32_t count, gpu::Buffer<uint32_t>& counts) const {
  VKL_CHECK(a.size() >= count && b.size() >= count && counts.size() >= 2)
      << "key count over " << count << " entries: buffers too small";
  counts.recordFill(cmd, 0u);
  gpu::computeBarrier(cmd);
  if (count > 0) pipeline_.dispatch(cmd, {a, b, counts}, L::ReduceParams{count, 0}, gpu::divUp(count, 256u));
  gpu::computeBarrier(cmd);
}

std::array<uint32_t, 2> KeyCounter::run(const gpu::Buffer<uint32_t>& a, const gpu::Buffer<uint32_t>& b,
                                        uint32_t count) const {
  ctx_.submitAndWait([&](VkCommandBuffer cmd) { record(cmd, a, b, count, counts_); }, "count_keys");
  const std::span<const uint32_t> c = counts_.hostView();  // host-visible: read in place, every frame
  return {c[0], c[1]};
}

}  // namespace vklabel::kernels
