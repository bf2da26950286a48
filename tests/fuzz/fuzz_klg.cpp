// ElasticFusion .klg logs: the index walk at open and the first frames' payloads.
#include <algorithm>

#include "core/io/frame_source.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vklabel;
  const std::string path = fuzz::writeInput("in.klg", data, size);
  io::LogOptions options;  // a camera small enough for the frames a fuzzer writes
  options.width = 8;
  options.height = 6;
  fuzz::expectOnlyVklabelErrors([&] {
    auto log = io::openLog(path, options);
    for (size_t i = 0; i < std::min<size_t>(log->size(), 3); ++i) log->read(i);
  });
  return 0;
}
