// ElasticFusion .klg: round trips from real logs, the byte layout, and bad files.
#include "core/io/klg.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>

#include "core/io/camera_file.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "tests/io/io_test_util.h"

namespace vklabel::test {
namespace {

using namespace vklabel::io;

// The file parsed independently of the reader under test.
struct ParsedFrame {
  size_t header_offset;
  int64_t timestamp_us;
  int32_t depth_size, image_size;
  std::vector<uint8_t> depth, image;
};
struct ParsedKlg {
  int32_t count = 0;
  std::vector<ParsedFrame> frames;
  size_t end = 0;  // offset after the last frame
};

ParsedKlg parseKlg(const std::vector<uint8_t>& b) {
  ParsedKlg k;
  std::memcpy(&k.count, b.data(), 4);
  size_t off = 4;
  for (int i = 0; i < k.count; ++i) {
    ParsedFrame f;
    f.header_offset = off;
    std::memcpy(&f.timestamp_us, &b[off], 8);
    std::memcpy(&f.depth_size, &b[off + 8], 4);
    std::memcpy(&f.image_size, &b[off + 12], 4);
    off += 16;
    f.depth.assign(b.begin() + long(off), b.begin() + long(off + size_t(f.depth_size)));
    off += size_t(f.depth_size);
    f.image.assign(b.begin() + long(off), b.begin() + long(off + size_t(f.image_size)));
    off += size_t(f.image_size);
    k.frames.push_back(std::move(f));
  }
  k.end = off;
  return k;
}

void appendRaw(std::vector<uint8_t>& out, const void* p, size_t n) {
  const auto* b = static_cast<const uint8_t*>(p);
  out.insert(out.end(), b, b + n);
}

CameraModel smallCamera(int w, int h) {
  CameraModel c;
  c.intrinsics = Intrinsics{w, h, 50.0, 51.0, w / 2.0 - 0.5, h / 2.0 - 0.5};
  c.depth_units_per_metre = 1000.0;
  c.fps = 30.0;
  return c;
}

// Depth in whole millimetres (exact through the klg), with some invalid pixels.
Frame syntheticFrame(int w, int h, int seed, double t, bool with_color = true) {
  Frame f;
  f.timestamp = t;
  f.depth = ImageF32(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      f.depth.at(u, v) =
          (u + v + seed) % 7 == 0 ? 0.0f : float((500 + 13 * u + 29 * v + seed) / 1000.0);
  if (with_color) {
    f.color = ImageRgb8(w, h);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        f.color.at(u, v, 0) = uint8_t(200);  // strongly red: a channel swap cannot hide
        f.color.at(u, v, 1) = uint8_t(4 * v);
        f.color.at(u, v, 2) = uint8_t(30 + seed);
      }
  }
  return f;
}

double meanAbsDiff(const ImageRgb8& a, const ImageRgb8& b) {
  EXPECT_EQ(a.data.size(), b.data.size());
  double s = 0;
  for (size_t i = 0; i < a.data.size() && i < b.data.size(); ++i)
    s += std::abs(int(a.data[i]) - int(b.data[i]));
  return s / double(a.data.size());
}

ImageRgb8 swapped(ImageRgb8 img) {
  for (size_t i = 0; i < img.data.size(); i += 3) std::swap(img.data[i], img.data[i + 2]);
  return img;
}

fs::path writeSevenScenesKlg(const fs::path& out, size_t frames, KlgWriterOptions opts,
                             std::vector<Frame>* source = nullptr) {
  auto src = openLog(dataPath("7scenes-redkitchen-seq01").string());
  KlgWriter w(out.string(), src->camera(), opts);
  for (size_t i = 0; i < frames; ++i) {
    Frame f = src->read(i);
    w.write(f);
    if (source) source->push_back(std::move(f));
  }
  w.close();
  return out;
}

TEST(KlgRoundTrip, SevenScenesKeepJpegIsLossless) {
  VKLABEL_REQUIRE_DATA(kitchen, "7scenes-redkitchen-seq01");
  const fs::path dir = freshOutputDir("io_klg_7s_keep");
  std::vector<Frame> source;
  KlgWriterOptions opts;
  opts.keep_jpeg = true;
  writeSevenScenesKlg(dir / "kitchen.klg", 10, opts, &source);
  auto klg = openLog((dir / "kitchen.klg").string());
  EXPECT_EQ(klg->format(), LogFormat::Klg);
  ASSERT_EQ(klg->size(), 10u);
  EXPECT_EQ(klg->cameraOrigin(), "kitchen.yaml");
  EXPECT_EQ(klg->camera().intrinsics.fx, 585.0);
  EXPECT_EQ(klg->camera().intrinsics.cx, 320.0);
  for (size_t i = 0; i < 10; ++i) {
    const Frame f = klg->read(i);
    EXPECT_NEAR(f.timestamp, source[i].timestamp, 1e-6);
    EXPECT_EQ(f.depth.data, source[i].depth.data) << "frame " << i;
    EXPECT_EQ(f.color_stored.codec, StoredImage::Codec::Jpeg) << "frame " << i;
    EXPECT_EQ(f.color_stored.bytes, source[i].color_stored.bytes) << "frame " << i;  // bytes copied
    EXPECT_EQ(f.color.data, source[i].color.data) << "frame " << i;
  }
}

TEST(KlgRoundTrip, SevenScenesElasticFusionChannelOrder) {
  VKLABEL_REQUIRE_DATA(kitchen, "7scenes-redkitchen-seq01");
  const fs::path dir = freshOutputDir("io_klg_7s_ef");
  std::vector<Frame> source;
  writeSevenScenesKlg(dir / "kitchen.klg", 3, {}, &source);
  auto klg = openLog((dir / "kitchen.klg").string());
  ASSERT_EQ(klg->size(), 3u);
  const Frame f = klg->read(2);
  EXPECT_EQ(f.depth.data, source[2].depth.data);
  EXPECT_EQ(f.color_stored.codec, StoredImage::Codec::None);  // stored bytes do not decode to f.color
  EXPECT_LT(meanAbsDiff(f.color, source[2].color), 2.0);  // one more q90 encode
  // As stored, a standard decoder sees red and blue swapped (what ElasticFusion expects).
  const ParsedKlg p = parseKlg(readBytes(dir / "kitchen.klg"));
  const ImageRgb8 stored = decodeJpeg(p.frames[2].image.data(), p.frames[2].image.size(), "test");
  EXPECT_LT(meanAbsDiff(stored, swapped(source[2].color)), 2.0);
  EXPECT_GT(meanAbsDiff(stored, source[2].color), 10.0);
}

TEST(KlgRoundTrip, PngColourSource) {
  const fs::path dir = freshOutputDir("io_klg_png");
  const fs::path tum = makeTumLog(dir / "tum");
  if (tum.empty()) GTEST_SKIP() << missingDataReason("tum-single-frame");
  auto src = openLog(tum.string());
  {
    KlgWriter w((dir / "tum.klg").string(), src->camera());
    for (size_t i = 0; i < src->size(); ++i) w.write(src->read(i));
    w.close();
  }
  auto klg = openLog((dir / "tum.klg").string());
  ASSERT_EQ(klg->size(), 3u);
  EXPECT_EQ(klg->camera().depth_units_per_metre, 1000.0);  // klg depth is millimetres
  EXPECT_EQ(klg->camera().intrinsics.fx, 525.0);           // carried over in tum.yaml
  const Frame a = src->read(1), b = klg->read(1);
  EXPECT_NEAR(b.timestamp, a.timestamp, 1e-6);
  EXPECT_LT(meanAbsDiff(a.color, b.color), 3.0);
  float worst = 0;
  for (size_t i = 0; i < a.depth.data.size(); ++i)
    worst = std::max(worst, std::abs(a.depth.data[i] - b.depth.data[i]));
  EXPECT_LE(worst, 0.0005f + 1e-6f);  // TUM's 0.2 mm units rounded to whole mm
}

TEST(KlgLayout, WrittenBytesFollowLogger2) {
  const fs::path dir = freshOutputDir("io_klg_layout");
  const int w = 64, h = 48;
  const std::vector<Frame> frames = {syntheticFrame(w, h, 0, 1.5),
                                     syntheticFrame(w, h, 1, 1.5333333, false),
                                     syntheticFrame(w, h, 2, 2.0)};
  {
    KlgWriter kw((dir / "s.klg").string(), smallCamera(w, h));
    for (const Frame& f : frames) kw.write(f);
    EXPECT_FALSE(fs::exists(dir / "s.klg"));  // only the temporary exists until close()
    kw.close();
  }
  const std::vector<uint8_t> bytes = readBytes(dir / "s.klg");
  const ParsedKlg k = parseKlg(bytes);
  ASSERT_EQ(k.count, 3);
  EXPECT_EQ(k.end, bytes.size());
  const int64_t stamps[] = {1500000, 1533333, 2000000};
  for (int i = 0; i < 3; ++i) {
    const ParsedFrame& p = k.frames[size_t(i)];
    EXPECT_EQ(p.timestamp_us, stamps[i]);
    // Depth: zlib stream of little-endian uint16 millimetres, row-major.
    std::vector<uint16_t> mm(size_t(w * h));
    uLongf len = uLongf(mm.size() * 2);
    ASSERT_EQ(uncompress(reinterpret_cast<Bytef*>(mm.data()), &len, p.depth.data(),
                         uLong(p.depth.size())),
              Z_OK);
    ASSERT_EQ(len, uLongf(w * h * 2));
    EXPECT_LT(p.depth_size, w * h * 2);  // compressed, not raw
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u)
        ASSERT_EQ(mm[size_t(v * w + u)],
                  uint16_t(std::lround(frames[size_t(i)].depth.at(u, v) * 1000.0)));
    if (i == 1) {
      EXPECT_EQ(p.image_size, 0);  // no colour
      continue;
    }
    ASSERT_GT(p.image.size(), 4u);
    EXPECT_EQ(p.image[0], 0xFF);
    EXPECT_EQ(p.image[1], 0xD8);
    EXPECT_EQ(p.image[p.image.size() - 2], 0xFF);
    EXPECT_EQ(p.image[p.image.size() - 1], 0xD9);
    const ImageRgb8 stored = decodeJpeg(p.image.data(), p.image.size(), "test");
    EXPECT_LT(meanAbsDiff(stored, swapped(frames[size_t(i)].color)), 3.0);
  }
  const CameraFile cam = readCameraFile((dir / "s.yaml").string());
  EXPECT_EQ(cam.width, w);
  EXPECT_EQ(cam.fy, 51.0);
  EXPECT_EQ(cam.depth_units_per_metre, 1000.0);
  EXPECT_EQ(cam.klg_jpeg_channels, "bgr");
  // The reader gives back what was written.
  auto src = openLog((dir / "s.klg").string());
  EXPECT_TRUE(src->read(1).color.empty());
  EXPECT_EQ(src->read(2).depth.data, frames[2].depth.data);
  EXPECT_LT(meanAbsDiff(src->read(2).color, frames[2].color), 3.0);
}

TEST(KlgReader, RawPayloadsAndDefaultCamera) {
  // Logger2's uncompressed mode: depth_size == w*h*2, image_size == w*h*3 (RGB, no swap).
  const fs::path dir = freshOutputDir("io_klg_raw");
  const int w = 640, h = 480;
  const Frame f = syntheticFrame(w, h, 3, 0.25);
  std::vector<uint16_t> mm(size_t(w * h));
  for (size_t i = 0; i < mm.size(); ++i) mm[i] = uint16_t(std::lround(f.depth.data[i] * 1000.0));
  std::vector<uint8_t> file;
  const int32_t count = 1, ds = w * h * 2, is = w * h * 3;
  const int64_t ts = 250000;
  appendRaw(file, &count, 4);
  appendRaw(file, &ts, 8);
  appendRaw(file, &ds, 4);
  appendRaw(file, &is, 4);
  appendRaw(file, mm.data(), size_t(ds));
  appendRaw(file, f.color.data.data(), size_t(is));
  writeBytes(dir / "raw.klg", file);  // no camera file: ElasticFusion's defaults
  auto src = openLog((dir / "raw.klg").string());
  EXPECT_EQ(src->camera().intrinsics.fx, 528.0);
  EXPECT_EQ(src->camera().intrinsics.cx, 320.0);
  EXPECT_NE(src->cameraOrigin().find("default"), std::string::npos);
  const Frame r = src->read(0);
  EXPECT_DOUBLE_EQ(r.timestamp, 0.25);
  EXPECT_EQ(r.depth.data, f.depth.data);
  EXPECT_EQ(r.color.data, f.color.data);
}

// 10 small frames; returns the parsed layout.
ParsedKlg writeSmallKlg(const fs::path& path, int w = 32, int h = 24) {
  KlgWriter kw(path.string(), smallCamera(w, h));
  for (int i = 0; i < 10; ++i) kw.write(syntheticFrame(w, h, i, i / 30.0));
  kw.close();
  return parseKlg(readBytes(path));
}

TEST(KlgErrors, TruncatedFile) {
  const fs::path dir = freshOutputDir("io_klg_trunc");
  const ParsedKlg k = writeSmallKlg(dir / "x.klg");
  auto bytes = readBytes(dir / "x.klg");
  const ParsedFrame& f7 = k.frames[7];
  const size_t cut = f7.header_offset + 16 + size_t(f7.depth_size) / 2;
  bytes.resize(cut);
  writeBytes(dir / "x.klg", bytes);
  const size_t expected = f7.header_offset + 16 + size_t(f7.depth_size) + size_t(f7.image_size);
  expectError([&] { openLog((dir / "x.klg").string()); },
              {(dir / "x.klg").string() + ": frame 7: truncated (expected " +
               std::to_string(expected) + " bytes, file ends at " + std::to_string(cut) + ")"});
  // Cut inside a frame header.
  bytes.resize(k.frames[3].header_offset + 5);
  writeBytes(dir / "x.klg", bytes);
  expectError([&] { openLog((dir / "x.klg").string()); }, {"x.klg: frame 3: truncated"});
}

TEST(KlgErrors, TrailingBytesAndBadHeader) {
  const fs::path dir = freshOutputDir("io_klg_trailing");
  writeSmallKlg(dir / "x.klg");
  auto bytes = readBytes(dir / "x.klg");
  bytes.insert(bytes.end(), 100, 0);
  writeBytes(dir / "x.klg", bytes);
  expectError([&] { openLog((dir / "x.klg").string()); },
              {"x.klg", "100 bytes after the 10 frames"});
  writeBytes(dir / "tiny.klg", {1, 0});
  expectError([&] { openLog((dir / "tiny.klg").string()); }, {"tiny.klg", "too short"});
}

TEST(KlgErrors, WrongResolutionInCameraFile) {
  const fs::path dir = freshOutputDir("io_klg_res");
  writeSmallKlg(dir / "x.klg");
  writeText(dir / "x.yaml", "width: 64\nheight: 48\nfx: 50\nfy: 50\ncx: 32\ncy: 24\n");
  auto src = openLog((dir / "x.klg").string());
  expectError([&] { src->read(4); },
              {(dir / "x.klg").string() + ": frame 4", "does not match the camera 64x48"});
}

TEST(KlgErrors, CorruptPayloads) {
  const fs::path dir = freshOutputDir("io_klg_corrupt");
  const ParsedKlg k = writeSmallKlg(dir / "x.klg");
  auto bytes = readBytes(dir / "x.klg");
  const ParsedFrame& f2 = k.frames[2];
  const size_t jpeg_at = f2.header_offset + 16 + size_t(f2.depth_size);
  for (size_t i = jpeg_at + 2; i < jpeg_at + 40; ++i) bytes[i] = 0xFF;  // wreck the JPEG header
  const size_t zlib_at = k.frames[5].header_offset + 16;
  for (size_t i = zlib_at; i < zlib_at + 8; ++i) bytes[i] ^= 0xA5;
  writeBytes(dir / "x.klg", bytes);
  auto src = openLog((dir / "x.klg").string());
  expectError([&] { src->read(2); }, {"x.klg: frame 2", "JPEG"});
  expectError([&] { src->read(5); }, {"x.klg: frame 5", "zlib"});
  EXPECT_NO_THROW(src->read(3));
}

TEST(KlgErrors, WriterChecksSizeAndCleansUp) {
  const fs::path dir = freshOutputDir("io_klg_writer");
  {
    KlgWriter kw((dir / "x.klg").string(), smallCamera(32, 24));
    kw.write(syntheticFrame(32, 24, 0, 0.0));
    expectError([&] { kw.write(syntheticFrame(16, 12, 0, 0.0)); },
                {"x.klg: frame 1", "16x12", "camera is 32x24"});
  }  // destroyed without close(): nothing is left
  EXPECT_TRUE(fs::is_empty(dir));
}

// Issue #27: a frame count of 2^31-1 reserved memory for it (bad_alloc without the file name);
// a timestamp of 1e300 was written as INT64_MIN.
TEST(KlgErrors, CountAndTimestampOutsideWhatTheFileHolds) {
  const fs::path dir = freshOutputDir("io_klg_count");
  writeSmallKlg(dir / "x.klg");
  auto bytes = readBytes(dir / "x.klg");
  for (int k = 0; k < 4; ++k) bytes[size_t(k)] = k < 3 ? 0xFF : 0x7F;  // int32 2147483647, little-endian
  writeBytes(dir / "x.klg", bytes);
  expectError([&] { openLog((dir / "x.klg").string()); },
              {"x.klg: frame 10: truncated (expected"});
  KlgWriter kw((dir / "t.klg").string(), smallCamera(32, 24));
  expectError([&] { kw.write(syntheticFrame(32, 24, 0, 1e300)); },
              {"t.klg: frame 0: timestamp 1e+300 s does not fit"});
}

}  // namespace
}  // namespace vklabel::test
