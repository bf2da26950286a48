#include "core/kernels/reference/reduction_reference.h"

#include "core/kernels/layout.h"

namespace vklabel::kernels {

NormalEquations normalEquationsReference(const std::vector<NormalEquationRow>& rows) {
  NormalEquations ne;
  for (const auto& r : rows) {
    if (!(r.weight > 0.0f)) continue;
    Eigen::Matrix<double, 6, 1> J;
    for (int a = 0; a < 6; ++a) J(a) = r.J[a];
    ne.JtJ += double(r.weight) * J * J.transpose();
    ne.Jtr += double(r.weight) * J * double(r.residual);
    ne.weighted_residual_sq += double(r.weight) * double(r.residual) * r.residual;
    ++ne.count;
  }
  return ne;
}

std::array<uint32_t, 2> countKeysReference(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  std::array<uint32_t, 2> n{0, 0};
  for (uint32_t k : a) n[0] += k != VKL_EMPTY_KEY;
  for (uint32_t k : b) n[1] += k != VKL_EMPTY_KEY;
  return n;
}

std::vector<uint32_t> streamCompactionReference(const std::vector<uint32_t>& flags) {
  std::vector<uint32_t> out;
  for (uint32_t i = 0; i < flags.size(); ++i)
    if (flags[i]) out.push_back(i);
  return out;
}

}  // namespace vklabel::kernels
