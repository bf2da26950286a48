// io::fileIsComplete, render's resume check: a frame whose files it counts as complete is never
// rendered again, so it must never throw (a resume would end instead of re-rendering), a PNG it
// accepts must not stay accepted when cut short (the case the check exists for: a disk that
// filled, a copy interrupted), and a file of no known format counts as complete exactly when it is
// not empty. The first byte picks the extension the check dispatches on, and for a PNG whether
// the chunks' CRCs are repaired first: without that almost every mutation fails the CRC check, and
// the chunk walk, the zlib stream and the cut after a whole PNG would be reached by the seeds alone.
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "core/io/files.h"
#include "tests/fuzz/fuzz_input.h"

namespace {

uint32_t crc32(const uint8_t* p, size_t n) {
  uint32_t crc = 0xffffffffu;
  for (size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

// Rewrites the CRC of every chunk whose length fits in the file, as a writer would have.
void repairPngCrcs(std::vector<uint8_t>& b) {
  for (size_t at = 8; at + 12 <= b.size();) {
    const size_t length = size_t(b[at]) << 24 | size_t(b[at + 1]) << 16 | size_t(b[at + 2]) << 8 | b[at + 3];
    if (length > b.size() - at - 12) return;
    const uint32_t crc = crc32(&b[at + 4], length + 4);
    for (int k = 0; k < 4; ++k) b[at + 8 + length + size_t(k)] = uint8_t(crc >> (24 - 8 * k));
    at += 12 + length;
  }
}

bool completeOrAbort(const std::string& path) {
  try {
    return vklabel::io::fileIsComplete(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "finding: fileIsComplete threw instead of answering: %s\n", e.what());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  using namespace vklabel;
  static const char* const kNames[] = {"frame.png", "frame.json", "frame.yaml", "frame.txt"};
  const uint8_t pick = data[0] % 4;
  std::vector<uint8_t> bytes(data + 1, data + size);
  if (pick == 0 && (data[0] & 0x80)) repairPngCrcs(bytes);
  const uint8_t* body = bytes.data();
  const size_t body_size = bytes.size();
  const bool complete = completeOrAbort(fuzz::writeInput(kNames[pick], body, body_size));
  if (pick == 0 && complete) {
    // Every strict prefix of a whole PNG misses at least IEND's CRC: the last byte cut, and one
    // more cut placed by the first byte's spare bits.
    for (const size_t cut : {body_size - 1, size_t((data[0] >> 2) & 31) * (body_size - 1) / 31})
      if (completeOrAbort(fuzz::writeInput("cut.png", body, cut))) {
        std::fprintf(stderr, "finding: a PNG cut to %zu of its %zu bytes still counts as complete\n", cut, body_size);
        std::abort();
      }
  }
  if (pick == 3 && complete != (body_size > 0)) {
    std::fprintf(stderr, "finding: a %zu-byte file of no known format counted as %s\n", body_size,
                 complete ? "complete" : "incomplete");
    std::abort();
  }
  return 0;
}
