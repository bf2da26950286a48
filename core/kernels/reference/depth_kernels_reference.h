#pragma once
// CPU references of the depth kernels (core/kernels/depth_kernels.h): the semantics the GPU
// versions are tested against. Linked by tests only.
#include <Eigen/Core>
#include <vector>

#include "core/kernels/depth_kernels.h"
#include "core/types/image.h"
#include "core/types/intrinsics.h"

namespace vklabel::kernels {

ImageF32 bilateralFilterReference(const ImageF32& depth, const BilateralConfig& config = {});
ImageF32 pyramidDownReference(const ImageF32& in, PyramidKind kind, float max_depth_diff_m = 0.09f);
void vertexNormalReference(const ImageF32& depth, const Intrinsics& K, std::vector<Eigen::Vector4f>& vertices,
                           std::vector<Eigen::Vector4f>& normals);

}  // namespace vklabel::kernels
