// Meshes: OBJ (+ MTL), STL (ascii and binary), VTK .vtp; the first byte picks the format.
#include "core/mesh/mesh_io.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  using namespace vklabel;
  static const char* const kNames[] = {"in.obj", "in.stl", "in.vtp"};
  const std::string path = fuzz::writeInput(kNames[data[0] % 3], data + 1, size - 1);
  fuzz::expectOnlyVklabelErrors([&] { mesh::loadMesh(path); });
  return 0;
}
