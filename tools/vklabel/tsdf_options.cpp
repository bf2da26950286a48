#include "tools/vklabel/tsdf_options.h"

namespace vklabel::cli {

void addTsdfOptions(CLI::App& app, tsdf::TsdfConfig& c, std::string& depth_noise) {
  app.add_option("--voxel", c.voxel_m, "Voxel size, metres")->capture_default_str();
  app.add_option("--truncation", c.truncation_m, "Truncation distance, metres (0: four voxels)")->capture_default_str();
  app.add_option("--max-depth", c.max_depth_m,
                 "Voxels beyond this depth are not integrated (samples to 3 sigma past it still count), metres")
      ->capture_default_str();
  app.add_option("--min-weight", c.min_weight, "Marching cubes skips voxels seen in fewer frames")->capture_default_str();
  app.add_option("--max-blocks", c.max_blocks, "Voxel blocks (8^3 voxels, 4 KiB each) the volume can hold")
      ->capture_default_str();
  app.add_option("--weight-reference-depth", c.weight_reference_m,
                 "Each frame weighs the inverse variance of its depth noise relative to this depth, metres "
                 "(0: every frame weighs 1)")
      ->capture_default_str();
  app.add_option("--truncation-sigmas", c.truncation_sigmas,
                 "The truncation at depth z is at least this many sigma(z) of the depth noise (0: fixed)")
      ->capture_default_str();
  app.add_option("--max-sigma", c.max_sigma_m,
                 "Marching cubes skips voxels whose averaged depth noise exceeds this, metres (0: none)")
      ->capture_default_str();
  app.add_flag_callback("--no-weight-dropoff", [&c] { c.weight_dropoff = false; },
               "Behind the surface, weigh every observation fully (default: falling to 0 at the truncation)");
  app.add_option("--depth-noise", depth_noise, "The sensor's depth noise sigma(z) = a + b (z - z0)^2 as a,b,z0 (metres)")
      ->capture_default_str();
}

}  // namespace vklabel::cli
