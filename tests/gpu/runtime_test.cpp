// The Vulkan runtime: device choice, buffers and images round-trip, validation.
#include <gtest/gtest.h>

#include <numeric>

#include "core/gpu/buffer.h"
#include "core/gpu/image.h"
#include "core/gpu/pipeline.h"
#include "tests/support/gpu_fixture.h"

namespace vklabel {
namespace {

std::vector<gpu::DeviceInfo> fakeDevices() {
  std::vector<gpu::DeviceInfo> d(3);
  d[0] = {.index = 0, .name = "llvmpipe (LLVM 15)", .type = VK_PHYSICAL_DEVICE_TYPE_CPU};
  d[1] = {.index = 1, .name = "Intel UHD 630", .type = VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU};
  d[2] = {.index = 2, .name = "NVIDIA H100 80GB HBM3", .type = VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU};
  return d;
}

TEST(DeviceChoice, PrefersDiscreteThenIntegratedThenAny) {
  auto d = fakeDevices();
  EXPECT_EQ(gpu::chooseDevice(d, ""), 2u);
  d.pop_back();
  EXPECT_EQ(gpu::chooseDevice(d, ""), 1u);
  d.pop_back();
  EXPECT_EQ(gpu::chooseDevice(d, ""), 0u);
}

TEST(DeviceChoice, ByIndexOrNameSubstring) {
  const auto d = fakeDevices();
  EXPECT_EQ(gpu::chooseDevice(d, "0"), 0u);
  EXPECT_EQ(gpu::chooseDevice(d, "h100"), 2u);
  EXPECT_EQ(gpu::chooseDevice(d, "LLVMPIPE"), 0u);
  EXPECT_THROW(gpu::chooseDevice(d, "7"), Error);
  try {
    gpu::chooseDevice(d, "radeon");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("NVIDIA H100"), std::string::npos) << "lists candidates: " << e.what();
  }
  EXPECT_THROW(gpu::chooseDevice({}, ""), Error);
}

using Runtime = test::GpuTest;

TEST_F(Runtime, ContextDescribesDevice) {
  EXPECT_FALSE(ctx().info().name.empty());
  EXPECT_TRUE(ctx().validationEnabled());
  EXPECT_GE(ctx().info().api_version, uint32_t(VK_API_VERSION_1_2));
}

TEST_F(Runtime, BufferRoundTripWithOffsets) {
  std::vector<uint32_t> v(1000);
  std::iota(v.begin(), v.end(), 7u);
  gpu::Buffer<uint32_t> b(ctx(), v.size());
  b.upload(v);
  EXPECT_EQ(b.download(), v);
  const std::vector<uint32_t> part{1, 2, 3};
  b.upload(part, 10);
  const auto back = b.download(5, 9);
  EXPECT_EQ(back, (std::vector<uint32_t>{16, 1, 2, 3, 20}));
  EXPECT_THROW(b.upload(part, 999), Error);
  EXPECT_THROW(b.download(2, 999), Error);
}

// Readbacks of a growing prefix (a map downloaded as it grows) through the reused, growing
// staging buffer: each gets exactly its own bytes.
TEST_F(Runtime, GrowingReadbacksGetTheirOwnBytes) {
  std::vector<uint32_t> v(1000);
  std::iota(v.begin(), v.end(), 3u);
  gpu::Buffer<uint32_t> b(ctx(), v.size());
  b.upload(v);
  for (size_t n : {10, 11, 16, 17, 1000, 12, 999}) {
    const auto back = b.download(n);
    EXPECT_EQ(back, std::vector<uint32_t>(v.begin(), v.begin() + long(n))) << n;
  }
}

TEST_F(Runtime, FillAndBarrier) {
  gpu::Buffer<uint32_t> b(ctx(), 64);
  ctx().submitAndWait([&](VkCommandBuffer cmd) {
    b.recordFill(cmd, 0xdeadbeefu);
    gpu::computeBarrier(cmd);
  });
  for (uint32_t x : b.download()) EXPECT_EQ(x, 0xdeadbeefu);
}

TEST_F(Runtime, ImageRoundTrip) {
  std::vector<float> texels(37 * 19);
  std::iota(texels.begin(), texels.end(), 0.5f);
  gpu::Image2D img(ctx(), 37, 19, VK_FORMAT_R32_SFLOAT);
  img.upload(texels.data(), texels.size() * sizeof(float));
  const auto bytes = img.download();
  ASSERT_EQ(bytes.size(), texels.size() * sizeof(float));
  std::vector<float> back(texels.size());
  std::memcpy(back.data(), bytes.data(), bytes.size());
  EXPECT_EQ(back, texels);
  EXPECT_THROW(img.upload(texels.data(), 3), Error);
}

TEST_F(Runtime, EmptyShaderIsAClearError) {
  EXPECT_THROW(gpu::ComputePipeline(ctx(), {.shader = {"empty.comp", {}}}), std::runtime_error);
}

}  // namespace
}  // namespace vklabel
