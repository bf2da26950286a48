#pragma once
// What every fuzz target shares: the readers take paths, so each input is written to a file of
// this process (tmpfs when there is one) with the extension the reader dispatches on, and any
// exception other than vklabel::Error (the readers' one way of refusing input) is a finding:
// bad_alloc, yaml-cpp or standard-library exceptions reach users as "internal error".
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "core/types/error.h"

namespace vklabel::fuzz {

inline std::filesystem::path scratchDir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
    std::filesystem::path d = base / ("vklabel-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string writeInput(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path path = scratchDir() / name;
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path.string();
}

inline void expectOnlyVklabelErrors(const std::function<void()>& read) {
  try {
    read();
  } catch (const vklabel::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "finding: a reader threw %s instead of vklabel::Error\n", e.what());
    std::abort();
  }
}

}  // namespace vklabel::fuzz
