#pragma once
// A plain row-major image with interleaved channels. Pixel (u, v) is column u, row v; pixel
// centres are at integer coordinates (see docs/conventions.md).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace vklabel {

template <typename T, int C = 1>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<T> data;  // width * height * C values

  Image() = default;
  Image(int w, int h, T fill = T{}) : width(w), height(h), data(size_t(w) * h * C, fill) {}

  static constexpr int channels = C;
  bool empty() const { return data.empty(); }
  size_t pixels() const { return size_t(width) * height; }
  T& at(int u, int v, int c = 0) { return data[(size_t(v) * width + u) * C + c]; }
  const T& at(int u, int v, int c = 0) const { return data[(size_t(v) * width + u) * C + c]; }
  T* row(int v) { return data.data() + size_t(v) * width * C; }
  const T* row(int v) const { return data.data() + size_t(v) * width * C; }
};

using ImageRgb8 = Image<uint8_t, 3>;
using ImageGray8 = Image<uint8_t, 1>;
using ImageU16 = Image<uint16_t, 1>;
using ImageF32 = Image<float, 1>;

}  // namespace vklabel
