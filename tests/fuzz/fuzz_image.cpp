// PNG (depth, colour, labels) and JPEG; the first byte picks the decoder so one corpus serves all.
#include "core/io/image_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  using namespace vklabel;
  const std::string path = fuzz::writeInput("in.img", data + 1, size - 1);
  fuzz::expectOnlyVklabelErrors([&] {
    switch (data[0] % 4) {
      case 0: io::readPngU16(path); break;
      case 1: io::readPngRgb8(path); break;
      case 2: io::readPngGray8(path); break;
      default: io::decodeJpeg(data + 1, size - 1, "in.jpg"); break;
    }
  });
  return 0;
}
