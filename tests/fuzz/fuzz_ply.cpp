// PLY (io::readPly: surfel maps, meshes, scene clouds).
#include "core/io/ply.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vklabel::fuzz::writeInput("in.ply", data, size);
  vklabel::fuzz::expectOnlyVklabelErrors([&] { vklabel::io::readPly(path); });
  return 0;
}
