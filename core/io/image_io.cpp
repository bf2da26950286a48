#include "core/io/image_io.h"

#include <libdeflate.h>
#include <png.h>
#include <turbojpeg.h>

#include <cctype>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>

#include "core/io/detail/png_runs.h"
#include "core/io/files.h"
#include "core/types/error.h"

namespace vklabel::io {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// PNG. libpng reports errors by calling our error function, which must not return; we longjmp
// back to the setjmp in the decoding function (no C++ object is created between the setjmp and
// the libpng calls, so no destructor is skipped) and throw from there.

struct PngContext {
  const uint8_t* data = nullptr;  // reading: the whole file in memory
  size_t size = 0;
  size_t pos = 0;
  std::jmp_buf jump;
  char message[256] = {};
};

void pngError(png_structp png, png_const_charp msg) {
  auto* ctx = static_cast<PngContext*>(png_get_error_ptr(png));
  std::snprintf(ctx->message, sizeof ctx->message, "%s", msg);
  std::longjmp(ctx->jump, 1);
}

void pngWarning(png_structp, png_const_charp) {}  // e.g. "known incorrect sRGB profile": noise

void pngRead(png_structp png, png_bytep dst, png_size_t n) {
  auto* ctx = static_cast<PngContext*>(png_get_io_ptr(png));
  if (ctx->size - ctx->pos < n) png_error(png, "truncated (file ends inside the image data)");
  std::memcpy(dst, ctx->data + ctx->pos, n);
  ctx->pos += n;
}

enum class PngWant { U16Gray, Rgb8, Gray8 };

const char* colorTypeName(int color_type) {
  switch (color_type) {
    case PNG_COLOR_TYPE_GRAY: return "grey";
    case PNG_COLOR_TYPE_GRAY_ALPHA: return "grey+alpha";
    case PNG_COLOR_TYPE_RGB: return "RGB";
    case PNG_COLOR_TYPE_RGB_ALPHA: return "RGBA";
    case PNG_COLOR_TYPE_PALETTE: return "palette";
    default: return "unknown";
  }
}

struct PngHeader {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0;
  bool converted = false;  // the pixels differ from the stored samples (expanded, scaled, stripped)
};

// Decodes `bytes` into `pixels` (rows packed, `channels` x `bytes_per_sample` per pixel).
// Returns an empty string on success, else the problem (the caller adds the file name).
std::string decodePng(const std::vector<uint8_t>& bytes, PngWant want, PngHeader& hdr,
                      std::vector<uint8_t>& pixels, std::vector<png_bytep>& rows) {
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0) return "not a PNG file";
  PngContext ctx;
  ctx.data = bytes.data();
  ctx.size = bytes.size();
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &ctx, pngError, pngWarning);
  if (!png) return "out of memory";
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return "out of memory";
  }
  // Everything from here to the end is either C or set up before the longjmp can happen.
  std::string problem;
  if (setjmp(ctx.jump)) {
    png_destroy_read_struct(&png, &info, nullptr);
    return ctx.message;
  }
  png_set_read_fn(png, &ctx, pngRead);
  png_read_info(png, info);
  hdr.width = png_get_image_width(png, info);
  hdr.height = png_get_image_height(png, info);
  hdr.bit_depth = png_get_bit_depth(png, info);
  hdr.color_type = png_get_color_type(png, info);
  const bool gray = hdr.color_type == PNG_COLOR_TYPE_GRAY;
  switch (want) {
    case PngWant::U16Gray:
      if (!gray || hdr.bit_depth != 16)
        problem = "depth PNG must be 16-bit single-channel, got " + std::to_string(hdr.bit_depth) +
                  "-bit " + colorTypeName(hdr.color_type);
      else
        png_set_swap(png);  // PNG stores 16-bit samples big-endian
      break;
    case PngWant::Gray8:
      // Labels: grey or palette indices of up to 8 bits, unpacked without scaling.
      if ((!gray && hdr.color_type != PNG_COLOR_TYPE_PALETTE) || hdr.bit_depth > 8)
        problem = "label PNG must be 8-bit single-channel, got " + std::to_string(hdr.bit_depth) +
                  "-bit " + colorTypeName(hdr.color_type);
      else
        png_set_packing(png);
      break;
    case PngWant::Rgb8:
      hdr.converted = hdr.color_type != PNG_COLOR_TYPE_RGB || hdr.bit_depth != 8 ||
                      png_get_valid(png, info, PNG_INFO_tRNS);
      if (hdr.color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
      if (gray && hdr.bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
      if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
      if (hdr.bit_depth == 16) png_set_scale_16(png);
      if (gray || hdr.color_type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
      png_set_strip_alpha(png);
      break;
  }
  if (problem.empty()) {
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    const size_t rowbytes = png_get_rowbytes(png, info);
    const size_t expected = size_t(hdr.width) * (want == PngWant::U16Gray ? 2
                                                 : want == PngWant::Rgb8  ? 3
                                                                          : 1);
    // Deflate expands at most ~1032:1, so a header declaring more pixels than the file can hold
    // is refused before the pixels are allocated (a 69-byte PNG declaring 20000x20000 took 790 MB).
    const double decoded_bytes = double(rowbytes) * double(hdr.height);
    if (rowbytes != expected) {
      problem = "unexpected PNG layout after conversion";
    } else if (decoded_bytes > double(bytes.size()) * 1100.0 + 65536.0) {
      problem = "the header declares " + std::to_string(hdr.width) + "x" + std::to_string(hdr.height) +
                " pixels, more than its " + std::to_string(bytes.size()) + " bytes can hold (a corrupt or hostile file)";
    } else {
      pixels.resize(rowbytes * hdr.height);
      rows.resize(hdr.height);
      for (png_uint_32 y = 0; y < hdr.height; ++y) rows[y] = pixels.data() + y * rowbytes;
      png_read_image(png, rows.data());
      png_read_end(png, nullptr);
    }
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return problem;
}

template <typename ImageT>
ImageT decodePngAs(const std::string& path, const std::vector<uint8_t>& bytes, PngWant want, PngHeader& hdr) {
  std::vector<uint8_t> pixels;
  std::vector<png_bytep> rows;
  const std::string problem = decodePng(bytes, want, hdr, pixels, rows);
  VKL_CHECK(problem.empty()) << path << ": " << problem;
  ImageT img(int(hdr.width), int(hdr.height));
  std::memcpy(img.data.data(), pixels.data(), pixels.size());
  return img;
}

template <typename ImageT>
ImageT readPngAs(const std::string& path, PngWant want) {
  PngHeader hdr;
  return decodePngAs<ImageT>(path, readFileBytes(path), want, hdr);
}

// The photo encoder (PngContent::Photo): every row gets the Up filter (one filter, no per-row
// choice), then the whole image is compressed in one call by libdeflate at level 1. On camera
// colour and sensor depth that is 4-5x fewer instructions than libpng at zlib level 3 with its
// filter heuristics, at about the same size (docs/benchmarks.md, "PNG encoder settings").
// row(y) gives row y in PNG byte order (16-bit samples big-endian) and must not throw.
struct DeflateScratch {
  libdeflate_compressor* compressor = libdeflate_alloc_compressor(1);
  std::vector<uint8_t> prior, filtered, zlib;
  ~DeflateScratch() { libdeflate_free_compressor(compressor); }
};

void encodePhotoPng(const std::string& what, int width, int height, int bit_depth, int color_type, int channels,
                    const std::function<const uint8_t*(int)>& row, std::vector<uint8_t>& out) {
  thread_local DeflateScratch scratch;  // one compressor per thread, buffers reused
  VKL_CHECK(scratch.compressor) << what << ": PNG encoding failed: out of memory";
  const size_t row_bytes = size_t(width) * size_t(channels) * size_t(bit_depth / 8);
  // row(y)'s pointer may not outlive the next call (a caller's row buffer): the prior row is copied.
  scratch.prior.assign(row_bytes, 0);  // the first row's prior row is zeros (PNG 1.2, 6.3)
  std::vector<uint8_t>& f = scratch.filtered;
  f.resize((row_bytes + 1) * size_t(height));
  for (int y = 0; y < height; ++y) {
    uint8_t* dst = f.data() + size_t(y) * (row_bytes + 1);
    const uint8_t* src = row(y);
    uint8_t* prior = scratch.prior.data();
    dst[0] = 2;  // Up
    for (size_t i = 0; i < row_bytes; ++i) dst[1 + i] = uint8_t(src[i] - prior[i]);
    std::memcpy(prior, src, row_bytes);
  }
  std::vector<uint8_t>& z = scratch.zlib;
  z.resize(libdeflate_zlib_compress_bound(scratch.compressor, f.size()));
  const size_t n = libdeflate_zlib_compress(scratch.compressor, f.data(), f.size(), z.data(), z.size());
  VKL_CHECK(n > 0) << what << ": PNG encoding failed: the compressed image exceeds its bound";
  z.resize(n);
  detail::writePngChunks(width, height, bit_depth, color_type, z, out);
}

// Either encoder by content; `out` is replaced. Throws naming `what`.
void encodePng(const std::string& what, int width, int height, int bit_depth, int color_type, PngContent content,
               const std::function<const uint8_t*(int)>& row, std::vector<uint8_t>& out) {
  out.clear();
  if (content == PngContent::Runs) {
    VKL_CHECK(color_type == PNG_COLOR_TYPE_GRAY) << what << ": run-length PNGs are single-channel";
    detail::encodeRunsPng(width, height, bit_depth / 8, row, out);
    return;
  }
  const int channels = color_type == PNG_COLOR_TYPE_RGB ? 3 : 1;
  encodePhotoPng(what, width, height, bit_depth, color_type, channels, row, out);
}

// Rows of 16-bit samples in PNG byte order, each filled by fill(y, values) and swapped in a row
// buffer here: libpng's own swap (png_set_swap) works sample by sample and costs several times this
// loop (docs/benchmarks.md).
std::function<const uint8_t*(int)> bigEndianRows(int width, const std::function<void(int, uint16_t*)>& fill,
                                                 std::vector<uint16_t>& buffer) {
  buffer.resize(size_t(width));
  return [&fill, &buffer](int y) {
    fill(y, buffer.data());
    for (uint16_t& v : buffer) v = uint16_t(v >> 8 | v << 8);
    return reinterpret_cast<const uint8_t*>(buffer.data());
  };
}

template <typename ImageT>
void checkWritable(const std::string& path, const ImageT& img) {
  VKL_CHECK(img.width > 0 && img.height > 0 && img.data.size() == img.pixels() * ImageT::channels)
      << path << ": cannot write an empty or inconsistent " << img.width << "x" << img.height
      << " image";
}

template <typename ImageT>
std::vector<uint8_t> encodeOrThrow(const std::string& what, const ImageT& img, int bit_depth,
                                   int color_type, PngContent content = PngContent::Photo) {
  checkWritable(what, img);
  std::vector<uint8_t> out;
  if constexpr (sizeof(img.data[0]) == 2) {
    std::vector<uint16_t> buffer;
    const auto fill = [&](int y, uint16_t* values) { std::memcpy(values, img.row(y), size_t(img.width) * 2); };
    encodePng(what, img.width, img.height, bit_depth, color_type, content, bigEndianRows(img.width, fill, buffer), out);
  } else {
    const auto row = [&](int y) { return reinterpret_cast<const uint8_t*>(img.row(y)); };
    encodePng(what, img.width, img.height, bit_depth, color_type, content, row, out);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// JPEG via TurboJPEG.

struct TjHandle {
  tjhandle h;
  explicit TjHandle(tjhandle handle) : h(handle) {}
  ~TjHandle() {
    if (h) tjDestroy(h);
  }
  TjHandle(const TjHandle&) = delete;
  TjHandle& operator=(const TjHandle&) = delete;
};

}  // namespace

ImageU16 readPngU16(const std::string& path, StoredImage* stored) {
  std::vector<uint8_t> bytes = readFileBytes(path);
  PngHeader hdr;
  ImageU16 img = decodePngAs<ImageU16>(path, bytes, PngWant::U16Gray, hdr);
  if (stored) *stored = {StoredImage::Codec::Png, std::move(bytes)};
  return img;
}

ImageRgb8 readPngRgb8(const std::string& path) { return readPngAs<ImageRgb8>(path, PngWant::Rgb8); }

ImageGray8 readPngGray8(const std::string& path) {
  return readPngAs<ImageGray8>(path, PngWant::Gray8);
}

void writePngU16(const std::string& path, const ImageU16& img, PngContent content) {
  const auto bytes = encodeOrThrow(path, img, 16, PNG_COLOR_TYPE_GRAY, content);
  writeFileAtomic(path, bytes.data(), bytes.size());
}

void writePngRgb8(const std::string& path, const ImageRgb8& img) {
  const auto bytes = encodeOrThrow(path, img, 8, PNG_COLOR_TYPE_RGB);
  writeFileAtomic(path, bytes.data(), bytes.size());
}

void writePngGray8(const std::string& path, const ImageGray8& img, PngContent content) {
  const auto bytes = encodeOrThrow(path, img, 8, PNG_COLOR_TYPE_GRAY, content);
  writeFileAtomic(path, bytes.data(), bytes.size());
}

void encodePngU16(int width, int height, PngContent content, const std::function<void(int, uint16_t*)>& row,
                  std::vector<uint8_t>& out) {
  VKL_CHECK(width > 0 && height > 0) << "cannot encode an empty " << width << "x" << height << " PNG";
  thread_local std::vector<uint16_t> buffer;  // one row; kept, so no allocation per image
  encodePng("PNG encode", width, height, 16, PNG_COLOR_TYPE_GRAY, content, bigEndianRows(width, row, buffer), out);
}

void encodePngGray8(int width, int height, PngContent content, const std::function<void(int, uint8_t*)>& row,
                    std::vector<uint8_t>& out) {
  VKL_CHECK(width > 0 && height > 0) << "cannot encode an empty " << width << "x" << height << " PNG";
  thread_local std::vector<uint8_t> buffer;  // one row; kept, so no allocation per image
  buffer.resize(size_t(width));
  const auto rows = [&](int y) {
    row(y, buffer.data());
    return static_cast<const uint8_t*>(buffer.data());
  };
  encodePng("PNG encode", width, height, 8, PNG_COLOR_TYPE_GRAY, content, rows, out);
}

std::vector<uint8_t> encodePngRgb8(const ImageRgb8& img) {
  return encodeOrThrow("PNG encode", img, 8, PNG_COLOR_TYPE_RGB);
}

ImageRgb8 decodeJpeg(const uint8_t* data, size_t size, const std::string& what) {
  VKL_CHECK(size >= 4 && data[0] == 0xFF && data[1] == 0xD8) << what << ": not a JPEG image";
  TjHandle tj(tjInitDecompress());
  VKL_CHECK(tj.h) << what << ": cannot initialise the JPEG decoder: " << tjGetErrorStr2(nullptr);
  int w = 0, h = 0, subsamp = 0, colorspace = 0;
  VKL_CHECK(tjDecompressHeader3(tj.h, data, static_cast<unsigned long>(size), &w, &h, &subsamp,
                                &colorspace) == 0)
      << what << ": corrupt JPEG header: " << tjGetErrorStr2(tj.h);
  VKL_CHECK(w > 0 && h > 0) << what << ": JPEG has no pixels";
  // Sequential JPEG spends at least 2 bits on each 8x8 block of each component (a DC and an
  // end-of-block code), under 256 pixels a byte; progressive and arithmetic coding can do better
  // only on near-uniform images, which the 4 M pixels of slack cover. So a header declaring more
  // than the file can hold is refused before the pixels are allocated (a 65280x65280 header in a few
  // kB took 12 GB), as is one beyond a sane size for a colour frame or a texture.
  const long long pixels = (long long)w * h;
  constexpr long long kMaxJpegPixels = 16384LL * 16384, kSlackPixels = 4LL << 20, kPixelsPerByte = 1024;
  VKL_CHECK(pixels <= kMaxJpegPixels && pixels <= kSlackPixels + kPixelsPerByte * (long long)size)
      << what << ": the JPEG header declares " << w << "x" << h << " pixels, more than "
      << (pixels > kMaxJpegPixels ? std::string("the 16384x16384 a colour frame or texture may have")
                                  : "its " + std::to_string(size) + " bytes can hold")
      << " (a corrupt or hostile file)";
  ImageRgb8 img(w, h);
  // Warnings ("premature end of JPEG file") count as errors: a half-grey frame is bad data.
  VKL_CHECK(tjDecompress2(tj.h, data, static_cast<unsigned long>(size), img.data.data(), w, 0, h,
                          TJPF_RGB, TJFLAG_ACCURATEDCT) == 0)
      << what << ": corrupt JPEG data: " << tjGetErrorStr2(tj.h);
  return img;
}

ImageRgb8 readJpeg(const std::string& path) {
  const std::vector<uint8_t> bytes = readFileBytes(path);
  return decodeJpeg(bytes.data(), bytes.size(), path);
}

std::vector<uint8_t> encodeJpeg(const ImageRgb8& img, int quality) {
  checkWritable("JPEG encode", img);
  VKL_CHECK(quality >= 1 && quality <= 100) << "JPEG quality must be 1..100, got " << quality;
  TjHandle tj(tjInitCompress());
  VKL_CHECK(tj.h) << "cannot initialise the JPEG encoder: " << tjGetErrorStr2(nullptr);
  unsigned char* buf = nullptr;
  unsigned long len = 0;
  const int rc = tjCompress2(tj.h, img.data.data(), img.width, 0, img.height, TJPF_RGB, &buf, &len,
                             TJSAMP_420, quality, TJFLAG_ACCURATEDCT);
  std::unique_ptr<unsigned char, void (*)(unsigned char*)> owned(buf, tjFree);
  VKL_CHECK(rc == 0) << "JPEG encoding failed: " << tjGetErrorStr2(tj.h);
  return {buf, buf + len};
}

ImageRgb8 readColorImage(const std::string& path, StoredImage* stored) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  const bool png = ext == ".png";
  VKL_CHECK(png || ext == ".jpg" || ext == ".jpeg")
      << path << ": unsupported colour image type '" << ext << "' (expected .png, .jpg, .jpeg)";
  std::vector<uint8_t> bytes = readFileBytes(path);
  PngHeader hdr;
  ImageRgb8 img = png ? decodePngAs<ImageRgb8>(path, bytes, PngWant::Rgb8, hdr)
                      : decodeJpeg(bytes.data(), bytes.size(), path);
  if (stored) {
    *stored = {};
    if (!png || !hdr.converted) *stored = {png ? StoredImage::Codec::Png : StoredImage::Codec::Jpeg, std::move(bytes)};
  }
  return img;
}

}  // namespace vklabel::io
