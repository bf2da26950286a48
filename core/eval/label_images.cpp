#include "core/eval/label_images.h"

#include <charconv>
#include <filesystem>
#include <fstream>
#include <optional>

#include "core/io/image_io.h"
#include "core/types/error.h"

namespace vklabel::eval {

namespace {

namespace fs = std::filesystem;

// A file name pattern: <digits><suffix>, the frame being the number plus `offset`.
struct Pattern {
  const char* suffix;
  LabelKind kind;
  int offset;
};
constexpr Pattern kPatterns[] = {
    {"-label.png", LabelKind::Class, 0},
    {"-class.png", LabelKind::Class, 0},
    {"-instance.png", LabelKind::Instance, 0},
    {"_labels.png", LabelKind::Class, -1},  // LabelFusion numbers images from 1
};

std::optional<int> frameOf(const std::string& name, LabelKind kind) {
  for (const Pattern& p : kPatterns) {
    const std::string suffix = p.suffix;
    if (p.kind != kind || name.size() <= suffix.size() ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix))
      continue;
    const std::string digits = name.substr(0, name.size() - suffix.size());
    int n = 0;
    const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), n);
    if (r.ec != std::errc() || r.ptr != digits.data() + digits.size()) continue;  // e.g. ..._color_labels.png
    return n + p.offset;
  }
  return std::nullopt;
}

}  // namespace

ImageU16 readLabelImage(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  VKL_CHECK(in.good()) << path << ": cannot open the label image";
  char h[26] = {};
  in.read(h, sizeof h);
  VKL_CHECK(in && std::string(h + 1, 3) == "PNG") << path << ": not a PNG file";
  const int bit_depth = uint8_t(h[24]), color_type = uint8_t(h[25]);
  VKL_CHECK(color_type == 0 && (bit_depth == 8 || bit_depth == 16))
      << path << ": a label image must be a grey PNG of 8 or 16 bits (this one has colour type " << color_type
      << ", bit depth " << bit_depth
      << "); colour label images such as LabelFusion's _color_labels.png are for viewing";
  if (bit_depth == 16) return io::readPngU16(path);
  const ImageGray8 g = io::readPngGray8(path);
  ImageU16 out(g.width, g.height);
  for (size_t i = 0; i < g.data.size(); ++i) out.data[i] = g.data[i];
  return out;
}

std::map<int, std::string> findLabelImages(const std::string& path, LabelKind kind) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec))
    return {{frameOf(fs::path(path).filename().string(), kind).value_or(0), path}};
  VKL_CHECK(fs::is_directory(path, ec)) << path << ": no such label image or folder";
  std::map<int, std::string> out;
  for (const fs::directory_entry& e : fs::directory_iterator(path)) {
    const std::string name = e.path().filename().string();
    if (const auto frame = frameOf(name, kind)) {
      const auto [it, inserted] = out.emplace(*frame, e.path().string());
      VKL_CHECK(inserted) << path << ": two label images for frame " << *frame << ": " << it->second << " and " << name;
    }
  }
  VKL_CHECK(!out.empty()) << path << ": no label images ("
                          << (kind == LabelKind::Class ? "NNNNNN-label.png, NNNNNN-class.png or NNNNNNNNNN_labels.png"
                                                       : "NNNNNN-instance.png")
                          << ")";
  return out;
}

LabelEvaluation evaluateLabels(const std::string& predicted, const std::string& reference, LabelKind kind) {
  const std::map<int, std::string> pred = findLabelImages(predicted, kind), ref = findLabelImages(reference, kind);
  // Two single files are one pair, whatever their names say.
  const bool single =
      pred.size() == 1 && ref.size() == 1 && fs::is_regular_file(predicted) && fs::is_regular_file(reference);
  LabelEvaluation result;
  std::vector<std::vector<LabelScore>> all;
  for (const auto& [frame, file] : pred) {
    const auto r = single ? ref.begin() : ref.find(frame);
    if (r == ref.end()) {
      result.only_predicted.push_back(frame);
      continue;
    }
    const ImageU16 p = readLabelImage(file), q = readLabelImage(r->second);
    VKL_CHECK(p.width == q.width && p.height == q.height)
        << file << " is " << p.width << "x" << p.height << " but its reference " << r->second << " is " << q.width
        << "x" << q.height;
    result.frames.push_back({frame, file, r->second, labelScores(p, q)});
    all.push_back(result.frames.back().scores);
  }
  if (!single)
    for (const auto& [frame, file] : ref)
      if (!pred.count(frame)) result.only_reference.push_back(frame);
  VKL_CHECK(!result.frames.empty()) << predicted << " and " << reference
                                    << " have no frame in common (frames are paired by the number in the file name)";
  result.overall = sumScores(all);
  return result;
}

}  // namespace vklabel::eval
