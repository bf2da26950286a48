#pragma once
// The TSDF volume's options, shared by `vklabel mesh` and `vklabel bench mesh`.
#include <CLI/CLI.hpp>
#include <string>

#include "core/tsdf/tsdf_config.h"

namespace vklabel::cli {

// Registers --voxel, --truncation, --max-depth, --min-weight, --max-blocks, --weight-reference-depth,
// --truncation-sigmas, --max-sigma and --depth-noise, with defaults in --help. depth_noise is the
// a,b,z0 text; the caller parses it into config with tsdf::parseDepthNoise after CLI11 has parsed.
void addTsdfOptions(CLI::App& app, tsdf::TsdfConfig& config, std::string& depth_noise);

}  // namespace vklabel::cli
