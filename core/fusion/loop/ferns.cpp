#include "core/fusion/loop/ferns.h"

#include <algorithm>
#include <random>

#include "core/types/error.h"

namespace vklabel::fusion {

FernDatabase::FernDatabase(const FernConfig& c) : config_(c), index_(size_t(std::max(c.ferns, 0))) {
  VKL_CHECK(c.ferns > 0 && c.width > 0 && c.height > 0 && c.max_depth_m > 0)
      << "ferns: need a positive fern count, encoding size and depth range";
  std::mt19937 rng(c.seed);
  std::uniform_int_distribution<int> u(0, c.width - 1), v(0, c.height - 1), level(0, 255);
  std::uniform_real_distribution<float> depth(0.0f, c.max_depth_m);
  ferns_.resize(size_t(c.ferns));
  for (Fern& f : ferns_) f = {u(rng), v(rng), depth(rng), uint8_t(level(rng)), uint8_t(level(rng)), uint8_t(level(rng))};
}

std::vector<uint8_t> FernDatabase::encode(const Frame& frame) const {
  const ImageF32& depth = frame.depth;
  VKL_CHECK(depth.width > 0 && depth.height > 0) << "ferns: frame " << frame.index << " has no depth image";
  const bool has_color = frame.color.width == depth.width && frame.color.height == depth.height;
  // Each fern looks at the mean of its cell of the full image (block averaging to 80x60; a
  // smaller image gives cells of one pixel).
  auto cell = [](int i, int n, int full) { return std::pair{i * full / n, std::max(i * full / n + 1, (i + 1) * full / n)}; };
  std::vector<uint8_t> code(ferns_.size());
  for (size_t k = 0; k < ferns_.size(); ++k) {
    const Fern& f = ferns_[k];
    double d = 0, rgb[3] = {0, 0, 0};
    int nd = 0, nc = 0;
    const auto [x0, x1] = cell(f.u, config_.width, depth.width);
    const auto [y0, y1] = cell(f.v, config_.height, depth.height);
    for (int y = y0; y < std::min(y1, depth.height); ++y)
      for (int x = x0; x < std::min(x1, depth.width); ++x) {
        const float z = depth.at(x, y);
        if (z > 0 && std::isfinite(z)) d += z, ++nd;
        if (has_color) {
          for (int c = 0; c < 3; ++c) rgb[c] += frame.color.at(x, y, c);
          ++nc;
        }
      }
    const float z = nd ? float(d / nd) : 0.0f;
    auto chan = [&](int c) { return nc ? rgb[c] / nc : 128.0; };
    code[k] = uint8_t((chan(0) > f.r) | ((chan(1) > f.g) << 1) | ((chan(2) > f.b) << 2) | ((z > f.depth_m) << 3));
  }
  return code;
}

FernMatch FernDatabase::bestMatch(const std::vector<uint8_t>& code, uint32_t max_time) const {
  VKL_CHECK(code.size() == ferns_.size()) << "ferns: code of " << code.size() << " ferns, database has " << ferns_.size();
  FernMatch best;
  if (keyframes_.empty()) return best;
  std::vector<uint32_t> same(keyframes_.size(), 0);
  for (size_t k = 0; k < ferns_.size(); ++k)
    for (uint32_t id : index_[k][code[k]]) ++same[id];
  for (size_t id = 0; id < keyframes_.size(); ++id) {
    if (keyframes_[id].time > max_time) continue;
    const float dis = 1.0f - float(same[id]) / float(ferns_.size());
    if (dis < best.dissimilarity) best = {int(id), dis};
  }
  return best;
}

bool FernDatabase::addIfNovel(const std::vector<uint8_t>& code, const Eigen::Isometry3d& T_world_camera, uint32_t time) {
  const FernMatch m = bestMatch(code, UINT32_MAX);
  if (m.keyframe >= 0 && m.dissimilarity <= config_.keyframe_dissimilarity) return false;
  const uint32_t id = uint32_t(keyframes_.size());
  keyframes_.push_back({time, T_world_camera, code});
  for (size_t k = 0; k < ferns_.size(); ++k) index_[k][code[k]].push_back(id);
  return true;
}

}  // namespace vklabel::fusion
