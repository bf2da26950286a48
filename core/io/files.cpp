#include "core/io/files.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>

#include "core/types/error.h"

namespace vklabel::io {

namespace fs = std::filesystem;

std::vector<uint8_t> readFileBytes(const std::string& path) {
  std::error_code ec;
  VKL_CHECK(fs::exists(path, ec)) << path << ": no such file";
  VKL_CHECK(!fs::is_directory(path, ec)) << path << ": is a folder, expected a file";
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  VKL_CHECK(f) << path << ": cannot open: " << std::strerror(errno);
  std::vector<uint8_t> bytes;
  uint8_t buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f.get())) > 0) bytes.insert(bytes.end(), buf, buf + n);
  VKL_CHECK(!std::ferror(f.get())) << path << ": read error: " << std::strerror(errno);
  return bytes;
}

std::string readTextFile(const std::string& path) {
  const std::vector<uint8_t> bytes = readFileBytes(path);
  return std::string(bytes.begin(), bytes.end());
}

std::string tempPathFor(const std::string& path) { return path + ".tmp-" + std::to_string(::getpid()); }

void commitTempFile(std::FILE* file, const std::string& tmp, const std::string& path, bool wrote, int write_errno) {
  const bool closed = std::fclose(file) == 0;
  if (!wrote || !closed) {
    std::remove(tmp.c_str());
    VKL_FAIL() << path << ": write failed: " << std::strerror(wrote ? errno : write_errno);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    VKL_FAIL() << path << ": cannot rename from '" << tmp << "': " << std::strerror(e);
  }
}

void writeFileAtomic(const std::string& path, const void* data, size_t size) {
  const std::string tmp = tempPathFor(path);
  FILE* f = std::fopen(tmp.c_str(), "wb");
  VKL_CHECK(f) << path << ": cannot create '" << tmp << "': " << std::strerror(errno);
  const bool wrote = std::fwrite(data, 1, size, f) == size;
  commitTempFile(f, tmp, path, wrote, errno);
}

}  // namespace vklabel::io
