#pragma once
// CPU references of the reductions (core/kernels/reduction.h): the results the GPU versions are
// tested against. Linked by tests only.
#include <array>
#include <cstdint>
#include <vector>

#include "core/kernels/reduction.h"

namespace vklabel::kernels {

NormalEquations normalEquationsReference(const std::vector<NormalEquationRow>& rows);
std::vector<uint32_t> streamCompactionReference(const std::vector<uint32_t>& flags);
std::array<uint32_t, 2> countKeysReference(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b);

}  // namespace vklabel::kernels
