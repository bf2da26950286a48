#pragma once
#include "core/gpu/context.h"
#include "tools/vklabel/commands.h"

namespace vklabel::cli {
inline gpu::ContextOptions contextOptions(const GlobalOptions& g) { return {.device = g.device, .validation = g.validation}; }
}  // namespace vklabel::cli
