#pragma once
// A Vulkan context with the Khronos validation layer on; any validation message fails the test.
// Device: $VKLABEL_TEST_DEVICE (default "llvmpipe", i.e. lavapipe, as in CI).
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>

#include "core/gpu/context.h"
#include "tests/support/test_support.h"

namespace vklabel::test {

class GpuTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ctx_ = std::make_unique<gpu::Context>(gpu::ContextOptions{.device = testDevice(), .validation = true});
  }
  static void TearDownTestSuite() { ctx_.reset(); }
  void TearDown() override {
    const auto messages = ctx_->validationMessages();
    for (size_t i = seen_; i < messages.size(); ++i) ADD_FAILURE() << "Vulkan validation: " << messages[i];
    seen_ = messages.size();
  }
  gpu::Context& ctx() { return *ctx_; }

  static inline std::unique_ptr<gpu::Context> ctx_;
  static inline size_t seen_ = 0;
};

}  // namespace vklabel::test
