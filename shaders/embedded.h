#pragma once
// SPIR-V compiled from shaders/*.comp at build time (cmake/EmbedShaders.cmake).
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace vklabel::shaders {

struct Spirv {
  const uint32_t* words;
  size_t count;
};

// The embedded module with this file name (e.g. "bilateral.comp"); throws if unknown.
Spirv get(std::string_view name);

}  // namespace vklabel::shaders
