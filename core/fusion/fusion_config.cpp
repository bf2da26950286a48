#include "core/fusion/fusion_config.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <variant>

#include "core/types/error.h"

namespace vklabel::fusion {

namespace {

using Field = std::variant<float*, int*, uint32_t*, bool*, double*>;

struct Named {
  const char* name;
  Field field;
};

// Every tunable of FusionConfig by the name of its member (the help of each is beside the member
// in fusion_config.h). The capacity and the loop/relocalisation switches have their own flags.
std::vector<Named> fields(FusionConfig& c) {
  return {
      {"depth_cutoff_m", &c.depth_cutoff_m},
      {"bilateral_radius", &c.bilateral_radius},
      {"bilateral_sigma_space_px", &c.bilateral_sigma_space_px},
      {"bilateral_sigma_depth_m", &c.bilateral_sigma_depth_m},
      {"bilateral_lattice", &c.bilateral_lattice},
      {"icp_checkerboard_min_pixels", &c.icp_checkerboard_min_pixels},
      {"icp_iterations_0", &c.icp_iterations[0]},
      {"icp_iterations_1", &c.icp_iterations[1]},
      {"icp_iterations_2", &c.icp_iterations[2]},
      {"icp_dist_threshold_m", &c.icp_dist_threshold_m},
      {"icp_angle_threshold_deg", &c.icp_angle_threshold_deg},
      {"icp_sigma_a", &c.icp_sigma_a},
      {"icp_sigma_b", &c.icp_sigma_b},
      {"icp_huber_k", &c.icp_huber_k},
      {"rgb_weight", &c.rgb_weight},
      {"intensity_sigma", &c.intensity_sigma},
      {"rgb_min_gradient_0", &c.rgb_min_gradient[0]},
      {"rgb_min_gradient_1", &c.rgb_min_gradient[1]},
      {"rgb_min_gradient_2", &c.rgb_min_gradient[2]},
      {"icp_min_step", &c.icp_min_step},
      {"track_groups", &c.track_groups},
      {"lost_min_inlier_fraction", &c.lost_min_inlier_fraction},
      {"lost_max_rmse_m", &c.lost_max_rmse_m},
      {"lost_max_condition", &c.lost_max_condition},
      {"lost_max_translation_m", &c.lost_max_translation_m},
      {"lost_max_rotation_deg", &c.lost_max_rotation_deg},
      {"max_splat_px", &c.max_splat_px},
      {"splat_depth_tolerance", &c.splat_depth_tolerance},
      {"confidence_threshold", &c.confidence_threshold},
      {"active_window", &c.active_window},
      {"unstable_window", &c.unstable_window},
      {"fuse_depth_window_m", &c.fuse_depth_window_m},
      {"fuse_angle_threshold_deg", &c.fuse_angle_threshold_deg},
      {"prediction_min_confidence", &c.prediction_min_confidence},
      {"warmup_frames", &c.warmup_frames},
      {"reuse_fusion_splat", &c.reuse_fusion_splat},
      {"frame_submissions", &c.frame_submissions},
      {"loop_check_interval", &c.loop_check_interval},
      {"loop_min_inlier_fraction", &c.loop_min_inlier_fraction},
      {"loop_max_rmse_m", &c.loop_max_rmse_m},
      {"loop_max_covariance", &c.loop_max_covariance},
      {"loop_min_inactive_fraction", &c.loop_min_inactive_fraction},
      {"loop_min_correction_m", &c.loop_min_correction_m},
      {"loop_min_correction_deg", &c.loop_min_correction_deg},
      {"loop_max_constraint_error_m", &c.loop_max_constraint_error_m},
      {"loop_constraint_grid", &c.loop_constraint_grid},
      {"fern_match_dissimilarity", &c.fern_match_dissimilarity},
      {"fern_keyframe_dissimilarity", &c.ferns.keyframe_dissimilarity},
      {"deformation_max_nodes", &c.deformation.max_nodes},
      {"deformation_w_rot", &c.deformation.w_rot},
      {"deformation_w_reg", &c.deformation.w_reg},
      {"deformation_w_con", &c.deformation.w_con},
  };
}

template <typename T>
T parseNumber(const std::string& name, const std::string& text) {
  std::istringstream in(text);
  T v{};
  in >> v;
  VKL_CHECK(in && in.peek() == std::char_traits<char>::eof())
      << "fusion parameter " << name << ": '" << text << "' is not a valid number";
  return v;
}

}  // namespace

std::vector<std::string> parameterNames() {
  FusionConfig c;
  std::vector<std::string> names;
  for (const auto& f : fields(c)) names.push_back(f.name);
  return names;
}

std::string parameterValue(const FusionConfig& config, const std::string& name) {
  FusionConfig c = config;
  for (const auto& f : fields(c)) {
    if (name != f.name) continue;
    std::ostringstream out;
    std::visit([&](auto* p) { out << *p; }, f.field);
    return out.str();
  }
  VKL_FAIL() << "unknown fusion parameter '" << name << "'";
}

void setParameter(FusionConfig& config, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  VKL_CHECK(eq != std::string::npos && eq > 0)
      << "fusion parameter: expected NAME=VALUE, got '" << assignment << "'";
  const std::string name = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  for (const auto& f : fields(config)) {
    if (name != f.name) continue;
    if (auto* b = std::get_if<bool*>(&f.field)) {
      VKL_CHECK(text == "0" || text == "1" || text == "true" || text == "false")
          << "fusion parameter " << name << ": expected true/false, got '" << text << "'";
      **b = text == "1" || text == "true";
    } else if (auto* u = std::get_if<uint32_t*>(&f.field)) {
      const long long v = parseNumber<long long>(name, text);
      VKL_CHECK(v >= 0 && v <= 0xffffffffll) << "fusion parameter " << name << ": " << v << " is out of range";
      **u = uint32_t(v);
    } else {
      std::visit([&](auto* p) { *p = parseNumber<std::remove_reference_t<decltype(*p)>>(name, text); }, f.field);
    }
    return;
  }
  std::string all;
  for (const auto& n : parameterNames()) all += (all.empty() ? "" : ", ") + n;
  VKL_FAIL() << "unknown fusion parameter '" << name << "'; known: " << all;
}

uint32_t splatDepthDropBits(float tolerance) {
  if (!(tolerance > 0.0f)) return 0;
  return uint32_t(std::clamp(std::lround(23.0 + std::log2(double(tolerance))), 0L, 23L));
}

}  // namespace vklabel::fusion
