// One Vulkan renderer for the whole test binary (instance and device creation
// is slow on lavapipe with validation), and a fixture that skips without a
// device and fails on any validation message a test causes.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "renderer/Renderer.hpp"

namespace thinvol::test {

inline gpu::Renderer* sharedRenderer(std::string* why = nullptr) {
  static std::string reason;
  static std::unique_ptr<gpu::Renderer> renderer = [] {
    gpu::RendererOptions o;
    o.instance.validation = true;  // tests always validate, whatever the build type
    auto r = gpu::Renderer::create(o);
    if (!r) {
      reason = r.error().message();
      return std::unique_ptr<gpu::Renderer>();
    }
    return std::move(*r);
  }();
  if (why) *why = reason;
  return renderer.get();
}

class ValidatedRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    renderer_ = sharedRenderer(&why);
    if (!renderer_) GTEST_SKIP() << "no Vulkan device: " << why;
    warnings0_ = renderer_->instance().warningCount();
    errors0_ = renderer_->instance().errorCount();
  }
  void TearDown() override {
    if (!renderer_) return;
    EXPECT_EQ(renderer_->instance().warningCount(), warnings0_) << "validation warnings";
    EXPECT_EQ(renderer_->instance().errorCount(), errors0_) << "validation errors";
  }

  gpu::Renderer* renderer_ = nullptr;
  std::uint32_t warnings0_ = 0, errors0_ = 0;
};

}  // namespace thinvol::test
