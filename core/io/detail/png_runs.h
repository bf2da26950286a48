#pragma once
// A PNG encoder for grey images made of runs: label ids, masks, and rendered depth (zero where
// no object is, smooth on the objects). Each row gets the Sub filter (a run of equal samples
// becomes a run of zero bytes), then the rows are compressed as zlib's Z_RLE strategy does,
// literals and matches at distance 1 only, in one DEFLATE block with its own Huffman codes.
// zlib spends many instructions per input byte on such images (hash slides, per-byte tallies,
// Adler-32 byte by byte); here runs are found 8 bytes at a time and their Adler-32 is one step
// (docs/benchmarks.md has the counts). The output is an ordinary PNG (RFC 1950/1951, PNG 1.2).
#include <cstdint>
#include <functional>
#include <vector>

namespace vklabel::io::detail {

// bytes_per_sample 1 or 2; row(y) returns row y in PNG byte order (16-bit samples big-endian).
// The file's bytes replace `out`'s contents (capacity kept).
void encodeRunsPng(int width, int height, int bytes_per_sample, const std::function<const uint8_t*(int)>& row,
                   std::vector<uint8_t>& out);

// The PNG around a zlib stream of filtered rows: signature, IHDR, one IDAT, IEND. Replaces `out`'s
// contents (capacity kept). Shared by both encoders (this one and image_io's photo encoder).
void writePngChunks(int width, int height, int bit_depth, int color_type, const std::vector<uint8_t>& zlib,
                    std::vector<uint8_t>& out);

}  // namespace vklabel::io::detail
