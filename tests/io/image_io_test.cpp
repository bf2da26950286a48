#include "core/io/files.h"
#include "core/io/image_io.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <functional>

#include "tests/io/io_test_util.h"

namespace vklabel::test {
namespace {

using namespace vklabel::io;

TEST(ImageIo, PngU16RoundTripIsExact) {
  const fs::path dir = freshOutputDir("io_png_u16");
  ImageU16 img(7, 5);
  for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = uint16_t(i * 1871 % 65536);
  img.data[0] = 0;
  img.data[1] = 65535;
  writePngU16((dir / "d.png").string(), img);
  const ImageU16 back = readPngU16((dir / "d.png").string());
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 5);
  EXPECT_EQ(back.data, img.data);
  // Atomic write: no temporary file is left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(ImageIo, PngRgbAndGrayRoundTripsAreExact) {
  const fs::path dir = freshOutputDir("io_png_rgb");
  ImageRgb8 rgb(9, 4);
  for (size_t i = 0; i < rgb.data.size(); ++i) rgb.data[i] = uint8_t(i * 37);
  writePngRgb8((dir / "c.png").string(), rgb);
  EXPECT_EQ(readPngRgb8((dir / "c.png").string()).data, rgb.data);
  ImageGray8 gray(3, 3);
  for (size_t i = 0; i < gray.data.size(); ++i) gray.data[i] = uint8_t(i);
  writePngGray8((dir / "g.png").string(), gray);
  EXPECT_EQ(readPngGray8((dir / "g.png").string()).data, gray.data);
  // A grey PNG read as colour is expanded to three equal channels.
  const ImageRgb8 expanded = readPngRgb8((dir / "g.png").string());
  EXPECT_EQ(expanded.at(2, 1, 0), 5);
  EXPECT_EQ(expanded.at(2, 1, 2), 5);
}

TEST(ImageIo, LabelPngSettingsRoundTripExactlyAndCompressRuns) {
  const fs::path dir = freshOutputDir("io_png_labels");
  // A mask-like image: one filled rectangle on zeros, and 16-bit ids in runs.
  ImageGray8 mask(640, 480, 0);
  ImageU16 ids(640, 480, 0);
  for (int v = 100; v < 300; ++v)
    for (int u = 200; u < 450; ++u) mask.at(u, v) = 255, ids.at(u, v) = uint16_t(u < 300 ? 3 : 0x0105);
  writePngGray8((dir / "m.png").string(), mask, PngContent::Runs);
  writePngU16((dir / "i.png").string(), ids, PngContent::Runs);
  EXPECT_EQ(readPngGray8((dir / "m.png").string()).data, mask.data);
  EXPECT_EQ(readPngU16((dir / "i.png").string()).data, ids.data);
  EXPECT_LT(fs::file_size(dir / "m.png"), 8000u);  // 307 kB of pixels in runs
  EXPECT_LT(fs::file_size(dir / "i.png"), 16000u);
}

// The row-by-row 16-bit encoder with both encoders gives PNGs that decode (libpng, zlib's
// inflate checking the Adler-32) to exactly the values given: zero background, a smooth
// surface, noise, the extremes, and odd sizes; the output buffer is reused across images.
TEST(ImageIo, RowEncodedU16PngsRoundTripExactly) {
  const fs::path dir = freshOutputDir("io_png_rows");
  std::vector<uint8_t> bytes;
  for (const auto& [w, h] : {std::pair{640, 480}, std::pair{1, 1}, std::pair{3, 7}, std::pair{33, 2}}) {
    ImageU16 img(w, h, 0);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        if (u > w / 4 && u < 3 * w / 4) img.at(u, v) = uint16_t(700 + u / 3 + v / 5);  // smooth, in mm
        if (v % 11 == 3) img.at(u, v) = uint16_t((u * 2654435761u + uint32_t(v)) >> 16);  // noise
      }
    img.data.back() = 65535;
    img.data.front() = 1;
    for (PngContent content : {PngContent::Runs, PngContent::Photo}) {
      encodePngU16(w, h, content, [&](int y, uint16_t* row) { std::copy(img.row(y), img.row(y) + w, row); }, bytes);
      const std::string path = (dir / ("d" + std::to_string(w) + "-" + std::to_string(int(content)) + ".png")).string();
      writeFileAtomic(path, bytes.data(), bytes.size());
      const ImageU16 back = readPngU16(path);
      ASSERT_EQ(back.width, w);
      ASSERT_EQ(back.height, h);
      EXPECT_EQ(back.data, img.data) << w << "x" << h << " content " << int(content);
    }
  }
  EXPECT_THROW(encodePngU16(0, 4, PngContent::Runs, [](int, uint16_t*) {}, bytes), Error);
}

// The run-length encoder on what is hard for it: incompressible noise (every byte value a
// literal, deep Huffman trees), runs longer than a match (258), runs of every length around the
// minimum match, two-valued and constant images, one-row and one-column images; 8 and 16 bits.
TEST(ImageIo, RunLengthPngEncoderRoundTripsEdgeCases) {
  const fs::path dir = freshOutputDir("io_png_runs");
  uint32_t state = 12345;
  auto rnd = [&] { return state = state * 1664525u + 1013904223u; };
  std::vector<std::function<uint16_t(int, int, int)>> patterns = {
      [&](int, int, int) { return uint16_t(rnd() >> 16); },                         // noise
      [](int, int, int) { return uint16_t(0); },                                    // all zero
      [](int, int, int) { return uint16_t(0xabcd); },                               // constant
      [](int u, int v, int) { return uint16_t((u / 7 + v) % 2 ? 0xffff : 0); },     // two values
      [](int u, int v, int w) { return uint16_t((u + v * w) % 11 < 3 ? u : 0); },   // runs of 1..8
      [&](int u, int, int) { return uint16_t(u % 600 < 520 ? 0 : rnd() % 4); },     // > 258 runs
      [&](int, int, int) { return uint16_t(rnd() % 3 == 0 ? rnd() >> 24 : 0); },     // sparse
  };
  const std::vector<std::pair<int, int>> sizes = {{1, 1}, {1, 37}, {1031, 1}, {5, 3}, {640, 48}, {2000, 9}};
  std::vector<uint8_t> bytes;
  int k = 0;
  for (const auto& pattern : patterns)
    for (const auto& [w, h] : sizes) {
      ImageU16 img(w, h);
      ImageGray8 img8(w, h);
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) img.at(u, v) = pattern(u, v, w), img8.at(u, v) = uint8_t(img.at(u, v) * 0x9e37u >> 8);
      const std::string p16 = (dir / ("a" + std::to_string(k) + ".png")).string();
      const std::string p8 = (dir / ("b" + std::to_string(k++) + ".png")).string();
      writePngU16(p16, img, PngContent::Runs);
      writePngGray8(p8, img8, PngContent::Runs);
      ASSERT_EQ(readPngU16(p16).data, img.data) << p16;
      ASSERT_EQ(readPngGray8(p8).data, img8.data) << p8;
    }
}

TEST(ImageIo, ReadsRealDepthAndColour) {
  VKLABEL_REQUIRE_DATA(d, "7scenes-redkitchen-seq01");
  const ImageU16 depth = readPngU16((d / "frame-000000.depth.png").string());
  ASSERT_EQ(depth.width, 640);
  ASSERT_EQ(depth.height, 480);
  uint16_t max = 0;
  size_t zeros = 0;
  for (uint16_t v : depth.data) {
    max = std::max(max, v);
    zeros += v == 0;
  }
  EXPECT_EQ(max, 3493);     // checked with an independent PNG reader
  EXPECT_EQ(zeros, 33257u);  // 10.83 % invalid
  StoredImage jpeg;
  const ImageRgb8 color = readColorImage((d / "frame-000000.color.jpg").string(), &jpeg);
  EXPECT_EQ(color.width, 640);
  EXPECT_EQ(color.height, 480);
  EXPECT_EQ(jpeg.codec, StoredImage::Codec::Jpeg);
  EXPECT_EQ(jpeg.bytes, readBytes(d / "frame-000000.color.jpg"));
}

// A colour PNG's bytes are kept only when they decode to the image unchanged: 8-bit RGB. Grey,
// RGBA and 16-bit PNGs are converted on reading, so a copy of their file would not be the image.
TEST(ImageIo, ColourPngBytesAreKeptOnlyWhenTheyAreTheImage) {
  const fs::path dir = freshOutputDir("io_png_stored");
  ImageRgb8 rgb(9, 4);
  for (size_t i = 0; i < rgb.data.size(); ++i) rgb.data[i] = uint8_t(i * 37);
  writePngRgb8((dir / "c.png").string(), rgb);
  StoredImage stored;
  EXPECT_EQ(readColorImage((dir / "c.png").string(), &stored).data, rgb.data);
  EXPECT_EQ(stored.codec, StoredImage::Codec::Png);
  EXPECT_EQ(stored.bytes, readBytes(dir / "c.png"));

  writePngGray8((dir / "g.png").string(), ImageGray8(3, 3, 7));
  ImageU16 wide(3, 3);
  wide.data.assign(9, 4000);
  writePngU16((dir / "w.png").string(), wide);  // 16-bit grey: scaled down and expanded
  for (const char* name : {"g.png", "w.png"}) {
    stored = {StoredImage::Codec::Jpeg, {1, 2, 3}};  // replaced, not left over
    EXPECT_EQ(readColorImage((dir / name).string(), &stored).width, 3) << name;
    EXPECT_EQ(stored.codec, StoredImage::Codec::None) << name;
    EXPECT_TRUE(stored.bytes.empty()) << name;
  }
}

TEST(ImageIo, JpegRoundTripIsClose) {
  ImageRgb8 img(64, 48);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      img.at(u, v, 0) = uint8_t(u * 4);
      img.at(u, v, 1) = uint8_t(v * 5);
      img.at(u, v, 2) = 128;
    }
  const auto bytes = encodeJpeg(img, 95);
  const ImageRgb8 back = decodeJpeg(bytes.data(), bytes.size(), "test");
  ASSERT_EQ(back.width, 64);
  double err = 0;
  for (size_t i = 0; i < img.data.size(); ++i)
    err += std::abs(int(img.data[i]) - int(back.data[i]));
  EXPECT_LT(err / double(img.data.size()), 2.0);
}

TEST(ImageIoErrors, MissingFile) {
  expectError([] { readPngU16("/nonexistent/depth.png"); },
              {"/nonexistent/depth.png", "no such file"});
}

TEST(ImageIoErrors, NotAPng) {
  const fs::path dir = freshOutputDir("io_not_png");
  writeText(dir / "x.png", "hello, I am text");
  expectError([&] { readPngRgb8((dir / "x.png").string()); }, {"x.png", "not a PNG"});
}

TEST(ImageIoErrors, TruncatedPng) {
  VKLABEL_REQUIRE_DATA(d, "7scenes-redkitchen-seq01");
  const fs::path dir = freshOutputDir("io_trunc_png");
  auto bytes = readBytes(d / "frame-000000.depth.png");
  bytes.resize(bytes.size() / 2);
  writeBytes(dir / "t.png", bytes);
  expectError([&] { readPngU16((dir / "t.png").string()); }, {"t.png", "truncated"});
}

TEST(ImageIoErrors, CorruptPngData) {
  VKLABEL_REQUIRE_DATA(d, "7scenes-redkitchen-seq01");
  const fs::path dir = freshOutputDir("io_corrupt_png");
  auto bytes = readBytes(d / "frame-000000.depth.png");
  for (size_t i = 200; i < 400; ++i) bytes[i] ^= 0x5A;  // inside the first IDAT chunk
  writeBytes(dir / "c.png", bytes);
  expectError([&] { readPngU16((dir / "c.png").string()); }, {"c.png: "});
}

// A header may not size the allocation: a tiny PNG declaring 20000x20000 is refused before its
// pixels are allocated (issue #27: a 69-byte file took ~790 MB).
TEST(ImageIoErrors, HeaderLargerThanTheFileCanHoldIsRefused) {
  const fs::path dir = freshOutputDir("io_png_bomb");
  ImageU16 one(1, 1);
  one.data[0] = 7;
  writePngU16((dir / "one.png").string(), one);
  auto bytes = readBytes(dir / "one.png");
  // IHDR is the first chunk: length (4) "IHDR" (4) width (4) height (4) ... CRC over type + data.
  ASSERT_EQ(std::string(bytes.begin() + 12, bytes.begin() + 16), "IHDR");
  for (size_t at : {16u, 20u}) {
    const uint32_t v = 20000;
    for (int k = 0; k < 4; ++k) bytes[at + size_t(k)] = uint8_t(v >> (24 - 8 * k));
  }
  uint32_t crc = 0xFFFFFFFFu;  // CRC-32 of PNG (ISO 3309), over "IHDR" and its 13 bytes
  for (size_t i = 12; i < 12 + 4 + 13; ++i) {
    crc ^= bytes[i];
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  crc ^= 0xFFFFFFFFu;
  for (int k = 0; k < 4; ++k) bytes[29 + size_t(k)] = uint8_t(crc >> (24 - 8 * k));
  writeBytes(dir / "bomb.png", bytes);
  expectError([&] { readPngU16((dir / "bomb.png").string()); },
              {"bomb.png", "declares 20000x20000 pixels, more than its"});
}

TEST(ImageIoErrors, WrongBitDepthForDepth) {
  VKLABEL_REQUIRE_DATA(d, "ycbv-frames");
  const std::string label = (d / "000001-label.png").string();
  expectError([&] { readPngU16(label); }, {label, "16-bit single-channel", "8-bit grey"});
  const std::string color = (d / "000001-color.png").string();
  expectError([&] { readPngU16(color); }, {color, "8-bit RGB"});
}

// tools/fuzz.sh's finding (fuzz_image, out of memory): a JPEG header's size was allocated as it came
// (65280 x 65280 x 3 bytes).
TEST(ImageIoErrors, JpegHeaderBeyondAColourFrameIsRefused) {
  VKLABEL_REQUIRE_DATA(d, "7scenes-redkitchen-seq01");
  auto bytes = readBytes(d / "frame-000000.color.jpg");
  size_t sof = 2;  // the frame header: FF C0..C2, length (2), precision (1), height (2), width (2)
  while (sof + 9 < bytes.size() && !(bytes[sof] == 0xFF && bytes[sof + 1] >= 0xC0 && bytes[sof + 1] <= 0xC2))
    sof += 2 + ((size_t(bytes[sof + 2]) << 8) | bytes[sof + 3]);
  ASSERT_LT(sof + 9, bytes.size()) << "no frame header";
  for (size_t at : {sof + 5, sof + 7}) {  // 65280 (0xFF00): libjpeg itself refuses more than 65500
    bytes[at] = 0xFF;
    bytes[at + 1] = 0x00;
  }
  expectError([&] { decodeJpeg(bytes.data(), bytes.size(), "frame 5 of x.klg"); },
              {"frame 5 of x.klg", "declares 65280x65280 pixels, more than the 16384x16384"});
  // 16384 x 8192 is a size a texture may have, but not from a file of this size.
  bytes[sof + 5] = 0x20;
  bytes[sof + 7] = 0x40;
  expectError([&] { decodeJpeg(bytes.data(), bytes.size(), "frame 6 of x.klg"); },
              {"frame 6 of x.klg", "declares 16384x8192 pixels, more than its " + std::to_string(bytes.size()) +
                                       " bytes can hold"});
}

TEST(ImageIoErrors, TruncatedJpeg) {
  VKLABEL_REQUIRE_DATA(d, "7scenes-redkitchen-seq01");
  auto bytes = readBytes(d / "frame-000000.color.jpg");
  bytes.resize(bytes.size() / 2);
  expectError([&] { decodeJpeg(bytes.data(), bytes.size(), "frame 3 of x.klg"); },
              {"frame 3 of x.klg", "corrupt JPEG"});
  expectError([&] { decodeJpeg(bytes.data() + 10, 100, "frame 4 of x.klg"); },
              {"frame 4 of x.klg", "not a JPEG"});
}

}  // namespace
}  // namespace vklabel::test
