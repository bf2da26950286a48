#pragma once
// PNG (read with libpng, written by our encoders) and JPEG (libjpeg-turbo) reading and writing. Every failure throws
// vklabel::Error naming the file and what was wrong (missing, truncated, wrong bit depth...).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/types/frame.h"
#include "core/types/image.h"

namespace vklabel::io {

// What a PNG holds, for the encoder. Both give ordinary PNGs that every reader opens.
// Photo: anything (colour, sensor depth): the Up filter on every row and libdeflate at level 1 over
// the whole image (far faster than libpng's zlib with filter heuristics, about the same size). Runs: single-channel images
// made of runs, such as label ids, masks and rendered depth (zero where no object is, smooth on
// the objects): the Sub filter and a run-length DEFLATE coder (detail/png_runs.h), far fewer
// instructions than zlib needs for them at a similar size (docs/benchmarks.md).
enum class PngContent { Photo, Runs };

// 16-bit single-channel PNG (depth). An 8-bit grey PNG is rejected: depth must be uint16. When
// `stored` is given, the file's bytes are kept there (its samples are the image).
ImageU16 readPngU16(const std::string& path, StoredImage* stored = nullptr);
void writePngU16(const std::string& path, const ImageU16& img, PngContent content = PngContent::Photo);

// 16-bit single-channel PNG encoded row by row: row(y, values) fills the `width` values of row y
// (so a caller converts its own layout, e.g. packed ids or float depth, without an intermediate
// image; row must not throw). The file's bytes replace `out`'s contents; its capacity is kept, so a caller that
// reuses `out` (one per thread) does not allocate per image.
void encodePngU16(int width, int height, PngContent content, const std::function<void(int y, uint16_t* values)>& row,
                  std::vector<uint8_t>& out);

// 8-bit PNG as RGB (grey and RGBA are converted; 16-bit colour is scaled down).
ImageRgb8 readPngRgb8(const std::string& path);
void writePngRgb8(const std::string& path, const ImageRgb8& img);
// 8-bit single-channel PNG (label images).
ImageGray8 readPngGray8(const std::string& path);
void writePngGray8(const std::string& path, const ImageGray8& img, PngContent content = PngContent::Photo);
// 8-bit single-channel PNG encoded row by row, as encodePngU16 (e.g. a mask from packed bits).
void encodePngGray8(int width, int height, PngContent content, const std::function<void(int y, uint8_t* values)>& row,
                    std::vector<uint8_t>& out);

// In-memory PNG encode of an RGB image (used by writers that do their own atomic file handling).
std::vector<uint8_t> encodePngRgb8(const ImageRgb8& img);

// JPEG. `what` names the source in error messages (a file path, or "frame 12 of x.klg").
ImageRgb8 decodeJpeg(const uint8_t* data, size_t size, const std::string& what);
ImageRgb8 readJpeg(const std::string& path);
std::vector<uint8_t> encodeJpeg(const ImageRgb8& img, int quality = 90);

// Colour image by extension (.png, .jpg, .jpeg); when `stored` is given, keeps the file's bytes
// there if they decode to the image unchanged: every JPEG, and PNGs already 8-bit RGB with no
// transparency (grey, palette, 16-bit or alpha PNGs are converted, so nothing is kept).
ImageRgb8 readColorImage(const std::string& path, StoredImage* stored = nullptr);

}  // namespace vklabel::io
