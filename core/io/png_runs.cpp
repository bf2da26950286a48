#include "core/io/detail/png_runs.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstring>

#include "core/types/error.h"

namespace vklabel::io::detail {
namespace {

// RFC 1951 3.2.5: length codes 257..285 as base length and extra bits.
constexpr std::array<uint16_t, 29> kLengthBase = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                                  31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<uint8_t, 29> kLengthExtra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                                  2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
// RFC 1951 3.2.7: the order in which the code-length code's lengths are sent.
constexpr std::array<uint8_t, 19> kCodeLengthOrder = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
constexpr int kMinMatch = 3, kMaxMatch = 258;
constexpr uint32_t kAdlerBase = 65521;

// Length code index (0..28) for match lengths 3..258; 258 has its own code (285), not 284 + 31.
constexpr std::array<uint8_t, kMaxMatch + 1> kLengthCode = [] {
  std::array<uint8_t, kMaxMatch + 1> t{};
  for (int c = 0; c < 28; ++c)
    for (int len = kLengthBase[size_t(c)]; len < kLengthBase[size_t(c) + 1] && len < kMaxMatch; ++len) t[size_t(len)] = uint8_t(c);
  t[kMaxMatch] = 28;
  return t;
}();

// LSB-first bit writer (RFC 1951 3.1.1); Huffman codes are stored bit-reversed for it.
class BitWriter {
 public:
  explicit BitWriter(std::vector<uint8_t>& out) : out_(out) {}
  void put(uint32_t value, int bits) {  // bits <= 32
    acc_ |= uint64_t(value) << n_;
    n_ += bits;
    while (n_ >= 8) {
      out_.push_back(uint8_t(acc_));
      acc_ >>= 8;
      n_ -= 8;
    }
  }
  void flush() {
    if (n_ > 0) out_.push_back(uint8_t(acc_));
    acc_ = 0;
    n_ = 0;
  }

 private:
  std::vector<uint8_t>& out_;
  uint64_t acc_ = 0;
  int n_ = 0;
};

// Huffman code lengths <= max_bits for the symbols with freq > 0 (0 for the others): minimum
// redundancy lengths by Moffat & Katajainen's in-place algorithm ("In-place calculation of
// minimum-redundancy codes", WADS 1995), then limited to max_bits by moving leaves down until the
// Kraft sum is exactly 1 again (as miniz's tdefl_huffman_enforce_max_code_size). Symbols with
// the same length keep no particular order; canonical codes are assigned from lengths alone.
void codeLengths(const uint32_t* freq, int n, int max_bits, uint8_t* lengths) {
  std::fill(lengths, lengths + n, uint8_t(0));
  std::vector<std::pair<uint32_t, int>> used;  // (frequency, symbol), ascending
  for (int s = 0; s < n; ++s)
    if (freq[s]) used.emplace_back(freq[s], s);
  if (used.empty()) return;
  if (used.size() == 1) {
    lengths[used[0].second] = 1;
    return;
  }
  std::sort(used.begin(), used.end());
  const int m = int(used.size());
  std::vector<uint64_t> a(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i) a[size_t(i)] = used[size_t(i)].first;
  // First pass: parent pointers and internal weights.
  a[0] += a[1];
  int root = 0, leaf = 2;
  for (int next = 1; next < m - 1; ++next) {
    if (leaf >= m || a[size_t(root)] < a[size_t(leaf)]) {
      a[size_t(next)] = a[size_t(root)];
      a[size_t(root++)] = uint64_t(next);
    } else {
      a[size_t(next)] = a[size_t(leaf++)];
    }
    if (leaf >= m || (root < next && a[size_t(root)] < a[size_t(leaf)])) {
      a[size_t(next)] += a[size_t(root)];
      a[size_t(root++)] = uint64_t(next);
    } else {
      a[size_t(next)] += a[size_t(leaf++)];
    }
  }
  // Second pass: internal node depths.
  a[size_t(m - 2)] = 0;
  for (int next = m - 3; next >= 0; --next) a[size_t(next)] = a[a[size_t(next)]] + 1;
  // Third pass: leaf depths, the deepest first.
  int avail = 1, used_nodes = 0, depth = 0, next = m - 1;
  root = m - 2;
  while (avail > 0) {
    while (root >= 0 && a[size_t(root)] == uint64_t(depth)) ++used_nodes, --root;
    while (avail > used_nodes) a[size_t(next--)] = uint64_t(depth), --avail;
    avail = 2 * used_nodes;
    ++depth;
    used_nodes = 0;
  }
  // a[i] is now the length of used[i]; count per length, limit, and hand the shortest lengths
  // to the most frequent symbols.
  std::array<int, 64> count{};
  for (int i = 0; i < m; ++i) ++count[std::min<size_t>(a[size_t(i)], 63)];
  for (int len = max_bits + 1; len < 64; ++len) count[size_t(max_bits)] += count[size_t(len)], count[size_t(len)] = 0;
  uint64_t kraft = 0;
  for (int len = 1; len <= max_bits; ++len) kraft += uint64_t(count[size_t(len)]) << (max_bits - len);
  while (kraft > (uint64_t(1) << max_bits)) {
    --count[size_t(max_bits)];
    for (int len = max_bits - 1; len > 0; --len)
      if (count[size_t(len)]) {
        --count[size_t(len)];
        count[size_t(len) + 1] += 2;
        break;
      }
    --kraft;
  }
  int i = m;
  for (int len = 1; len <= max_bits; ++len)
    for (int k = count[size_t(len)]; k > 0; --k) lengths[used[size_t(--i)].second] = uint8_t(len);
}

// Canonical codes for the lengths (RFC 1951 3.2.2), bit-reversed for the LSB-first writer.
void canonicalCodes(const uint8_t* lengths, int n, uint16_t* codes) {
  std::array<uint16_t, 16> count{}, next{};
  for (int s = 0; s < n; ++s) ++count[lengths[s]];
  count[0] = 0;
  uint32_t code = 0;
  for (int bits = 1; bits < 16; ++bits) {
    code = (code + count[size_t(bits) - 1]) << 1;
    next[size_t(bits)] = uint16_t(code);
  }
  for (int s = 0; s < n; ++s) {
    const int len = lengths[s];
    if (!len) continue;
    uint32_t c = next[size_t(len)]++, r = 0;
    for (int b = 0; b < len; ++b) r = (r << 1) | ((c >> b) & 1u);
    codes[s] = uint16_t(r);
  }
}

// Number of bytes from p (at most max) equal to c, compared 8 at a time.
size_t runLength(const uint8_t* p, size_t max, uint8_t c) {
  const uint64_t pattern = 0x0101010101010101ull * c;
  size_t n = 0;
  for (; n + 8 <= max; n += 8) {
    uint64_t w;
    std::memcpy(&w, p + n, 8);
    if (const uint64_t diff = w ^ pattern) return n + size_t(__builtin_ctzll(diff)) / 8;  // little-endian
  }
  while (n < max && p[n] == c) ++n;
  return n;
}

void put32(std::vector<uint8_t>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(uint8_t(v >> s));
}

// PNG chunk: length, type, data, CRC-32 of type and data.
void chunk(std::vector<uint8_t>& out, const char* type, const uint8_t* data, size_t bytes) {
  put32(out, uint32_t(bytes));
  const size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  if (bytes) out.insert(out.end(), data, data + bytes);
  put32(out, uint32_t(crc32(0, out.data() + start, uInt(bytes + 4))));
}

// Per thread, reused: the filtered image, its symbols and the compressed stream.
struct Scratch {
  std::vector<uint8_t> filtered, zlib;
  std::vector<uint16_t> symbols;  // < 256: literal byte; else 256 + match length (distance 1)
};

}  // namespace

void encodeRunsPng(int width, int height, int bytes_per_sample, const std::function<const uint8_t*(int)>& row,
                   std::vector<uint8_t>& out) {
  VKL_CHECK(width > 0 && height > 0 && (bytes_per_sample == 1 || bytes_per_sample == 2))
      << "cannot encode a " << width << "x" << height << " PNG of " << bytes_per_sample << "-byte samples";
  thread_local Scratch scratch;
  const size_t bpp = size_t(bytes_per_sample), rowbytes = size_t(width) * bpp, stride = rowbytes + 1;
  std::vector<uint8_t>& in = scratch.filtered;
  in.resize(stride * size_t(height));
  for (int y = 0; y < height; ++y) {
    const uint8_t* src = row(y);
    uint8_t* dst = in.data() + size_t(y) * stride;
    dst[0] = 1;  // Sub: each byte minus the same byte of the previous sample
    std::copy(src, src + bpp, dst + 1);
    for (size_t i = bpp; i < rowbytes; ++i) dst[1 + i] = uint8_t(src[i] - src[i - bpp]);
  }

  // LZ77 with distance-1 matches only (zlib's deflate_rle), Adler-32 of the input alongside:
  // a run of L bytes c after (a, b) gives a + L c and b + L a + c L (L + 1) / 2.
  std::vector<uint16_t>& symbols = scratch.symbols;
  symbols.clear();
  std::array<uint32_t, 286> lit_freq{};
  uint64_t a = 1, b = 0;
  const size_t n = in.size();
  for (size_t i = 0; i < n;) {
    const size_t run = i ? runLength(in.data() + i, std::min<size_t>(kMaxMatch, n - i), in[i - 1]) : 0;
    if (run >= size_t(kMinMatch)) {
      const uint64_t c = in[i - 1];
      b = (b + run * a + c * run * (run + 1) / 2) % kAdlerBase;
      a = (a + run * c) % kAdlerBase;
      symbols.push_back(uint16_t(256 + run));
      ++lit_freq[257 + kLengthCode[run]];
      i += run;
    } else {
      a += in[i];
      b += a;
      if ((i & 0xfff) == 0) a %= kAdlerBase, b %= kAdlerBase;  // well before uint64 could overflow
      symbols.push_back(in[i]);
      ++lit_freq[in[i]];
      ++i;
    }
  }
  a %= kAdlerBase;
  b %= kAdlerBase;
  lit_freq[256] = 1;  // end of block

  // Literal/length code (always >= 2 symbols: the first filter byte and the end of block, so the
  // code is complete) and the distance code: distance 1 only, one code of one bit (RFC 1951 3.2.7).
  std::array<uint8_t, 286 + 1> lengths{};  // literal/length lengths, then the one distance length
  codeLengths(lit_freq.data(), 286, 15, lengths.data());
  int hlit = 286;
  while (hlit > 257 && lengths[size_t(hlit) - 1] == 0) --hlit;
  lengths[size_t(hlit)] = 1;
  const int hdist = 1;
  std::array<uint16_t, 286> lit_code{};
  canonicalCodes(lengths.data(), hlit, lit_code.data());

  // The code lengths, run-length coded with symbols 16 (repeat 3-6), 17 (3-10 zeros) and 18
  // (11-138 zeros), and the code-length code for them (<= 7 bits).
  std::vector<std::pair<uint8_t, uint8_t>> cl;  // (symbol, extra bits value)
  const int total = hlit + hdist;
  for (int i = 0; i < total;) {
    const uint8_t len = lengths[size_t(i)];
    int run = 1;
    while (i + run < total && lengths[size_t(i + run)] == len) ++run;
    i += run;
    if (len == 0) {
      for (; run >= 11; run -= std::min(run, 138)) cl.emplace_back(18, uint8_t(std::min(run, 138) - 11));
      if (run >= 3) cl.emplace_back(17, uint8_t(run - 3)), run = 0;
      for (; run > 0; --run) cl.emplace_back(0, 0);
    } else {
      cl.emplace_back(len, 0), --run;
      for (; run >= 3; run -= std::min(run, 6)) cl.emplace_back(16, uint8_t(std::min(run, 6) - 3));
      for (; run > 0; --run) cl.emplace_back(len, 0);
    }
  }
  std::array<uint32_t, 19> cl_freq{};
  for (const auto& [sym, extra] : cl) ++cl_freq[sym];
  // A code of one symbol would be incomplete, which inflaters reject here: give it a partner.
  if (std::count_if(cl_freq.begin(), cl_freq.end(), [](uint32_t f) { return f > 0; }) < 2)
    ++cl_freq[cl_freq[0] ? 1 : 0];
  std::array<uint8_t, 19> cl_len{};
  std::array<uint16_t, 19> cl_code{};
  codeLengths(cl_freq.data(), 19, 7, cl_len.data());
  canonicalCodes(cl_len.data(), 19, cl_code.data());
  int hclen = 19;
  while (hclen > 4 && cl_len[kCodeLengthOrder[size_t(hclen) - 1]] == 0) --hclen;

  // zlib stream: header (deflate, 32 K window, no dictionary, check bits), one final dynamic
  // block, Adler-32.
  std::vector<uint8_t>& z = scratch.zlib;
  z.clear();
  z.push_back(0x78);
  z.push_back(0x01);
  BitWriter bits(z);
  bits.put(1, 1);  // final block
  bits.put(2, 2);  // dynamic Huffman codes
  bits.put(uint32_t(hlit - 257), 5);
  bits.put(uint32_t(hdist - 1), 5);
  bits.put(uint32_t(hclen - 4), 4);
  for (int i = 0; i < hclen; ++i) bits.put(cl_len[kCodeLengthOrder[size_t(i)]], 3);
  for (const auto& [sym, extra] : cl) {
    bits.put(cl_code[sym], cl_len[sym]);
    if (sym == 16) bits.put(extra, 2);
    if (sym == 17) bits.put(extra, 3);
    if (sym == 18) bits.put(extra, 7);
  }
  for (const uint16_t s : symbols) {
    if (s < 256) {
      bits.put(lit_code[s], lengths[s]);
      continue;
    }
    const uint32_t len = s - 256u, c = kLengthCode[len];
    bits.put(lit_code[257 + c], lengths[257 + c]);
    if (kLengthExtra[c]) bits.put(len - kLengthBase[c], kLengthExtra[c]);
    bits.put(0, 1);  // distance code 0: distance 1
  }
  bits.put(lit_code[256], lengths[256]);
  bits.flush();
  put32(z, uint32_t(b << 16 | a));

  writePngChunks(width, height, 8 * bytes_per_sample, 0 /* grey */, z, out);
}

void writePngChunks(int width, int height, int bit_depth, int color_type, const std::vector<uint8_t>& zlib,
                    std::vector<uint8_t>& out) {
  static constexpr uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  out.assign(kSignature, kSignature + 8);
  const uint32_t w = uint32_t(width), h = uint32_t(height);
  const uint8_t ihdr[13] = {uint8_t(w >> 24), uint8_t(w >> 16), uint8_t(w >> 8), uint8_t(w),
                            uint8_t(h >> 24), uint8_t(h >> 16), uint8_t(h >> 8), uint8_t(h),
                            uint8_t(bit_depth), uint8_t(color_type), 0, 0, 0 /* deflate, adaptive filters, no interlace */};
  chunk(out, "IHDR", ihdr, sizeof ihdr);
  chunk(out, "IDAT", zlib.data(), zlib.size());
  chunk(out, "IEND", nullptr, 0);
}

}  // namespace vklabel::io::detail
