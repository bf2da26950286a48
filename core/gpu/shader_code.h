#pragma once
// One embedded SPIR-V module. Each module's shaders are compiled at build time and declared as
// named constants in its generated `shaders.h` (cmake/EmbedShaders.cmake); pipelines take them.
#include <cstdint>
#include <span>
#include <string_view>

namespace vklabel::gpu {

struct ShaderCode {
  std::string_view name;  // the GLSL file name, for messages and kernel profiles
  std::span<const uint32_t> words;
};

}  // namespace vklabel::gpu
