#pragma once
// Private helpers of the mesh library: text scanning for the loaders, position keys for welding.
#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/types/mesh.h"

namespace vklabel::mesh::detail {

// The format parsers behind loadMesh; they return raw meshes (normals may be missing or zero,
// triangles may be none), loadMesh finishes them.
Mesh parseObj(const std::string& path, std::vector<std::string>& warnings);
Mesh parsePly(const std::string& path);
Mesh parseStl(const std::string& path);

// Area-weighted vertex normals (geometry.cpp), shared by computeVertexNormals and loadMesh.
std::vector<Eigen::Vector3f> areaWeightedNormals(const Mesh& mesh);

inline bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

// Splits the next whitespace-separated token off the front of s; empty when s has none left.
inline std::string_view nextToken(std::string_view& s) {
  size_t i = 0;
  while (i < s.size() && isSpace(s[i])) ++i;
  size_t j = i;
  while (j < s.size() && !isSpace(s[j])) ++j;
  const std::string_view tok = s.substr(i, j - i);
  s.remove_prefix(j);
  return tok;
}

// The whole token must be a number, finite unless allow_nonfinite (from_chars: locale-independent
// and fast).
template <typename T>
bool parseNumber(std::string_view tok, T& out, bool allow_nonfinite = false) {
  if (tok.size() > 1 && tok.front() == '+') tok.remove_prefix(1);
  const auto res = std::from_chars(tok.data(), tok.data() + tok.size(), out);
  if (tok.empty() || res.ec != std::errc() || res.ptr != tok.data() + tok.size()) return false;
  if constexpr (std::is_floating_point_v<T>) return allow_nonfinite || std::isfinite(out);
  return true;
}

// Splits text into lines (without '\n' / '\r\n') and counts them for error messages.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : rest_(text) {}
  bool next(std::string_view& line) {
    if (rest_.empty()) return false;
    const size_t nl = rest_.find('\n');
    line = rest_.substr(0, nl);
    rest_.remove_prefix(nl == std::string_view::npos ? rest_.size() : nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++number_;
    return true;
  }
  int number() const { return number_; }  // 1-based number of the line last returned
  std::string_view rest() const { return rest_; }

 private:
  std::string_view rest_;
  int number_ = 0;
};

// Bitwise key of a position: welding and seam-sharing treat only identical floats as one point.
struct PositionKey {
  uint32_t bits[3];
  explicit PositionKey(const Eigen::Vector3f& p) {
    for (int i = 0; i < 3; ++i) {
      const float f = p[i] == 0.0f ? 0.0f : p[i];  // -0 and +0 are the same point
      std::memcpy(&bits[i], &f, 4);
    }
  }
  bool operator==(const PositionKey& o) const {
    return bits[0] == o.bits[0] && bits[1] == o.bits[1] && bits[2] == o.bits[2];
  }
};
struct PositionKeyHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = k.bits[0];
    h = h * 0x9E3779B97F4A7C15ull ^ k.bits[1];
    h = h * 0x9E3779B97F4A7C15ull ^ k.bits[2];
    return size_t(h ^ (h >> 29));
  }
};

}  // namespace vklabel::mesh::detail
