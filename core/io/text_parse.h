#pragma once
// Scanning of text file formats (log lists, camera files, OBJ, PLY headers, STL): tokens, lines and
// locale-independent numbers. Errors stay with the callers, which know the file and the line.
#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace vklabel::io {

inline bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

// Without leading/trailing whitespace (and a Windows '\r'), e.g. for quoting a line in an error.
inline std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

// Everything before the first '#'.
inline std::string_view stripComment(std::string_view line) { return line.substr(0, line.find('#')); }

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

inline std::vector<std::string> splitWhitespace(std::string_view s) {
  std::vector<std::string> out;
  for (std::string_view tok = nextToken(s); !tok.empty(); tok = nextToken(s)) out.emplace_back(tok);
  return out;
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

// Any double the text spells, non-finite ones included; nullopt otherwise.
inline std::optional<double> parseDouble(std::string_view s) {
  double v = 0;
  if (!parseNumber(s, v, true)) return std::nullopt;
  return v;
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

}  // namespace vklabel::io
