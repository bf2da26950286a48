#include "core/io/files.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>
#include <zlib.h>

#include "core/io/yaml_file.h"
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
  // On disk before the name points at it: after a power loss the name holds the old file or the
  // whole new one (the rename alone may reach the disk before the data).
  if (wrote && (std::fflush(file) != 0 || ::fsync(::fileno(file)) != 0)) {
    wrote = false;
    write_errno = errno;
  }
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

namespace {

uint32_t bigEndian32(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | p[3]; }

bool pngIsComplete(const std::vector<uint8_t>& b) {
  static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (b.size() < 8 || std::memcmp(b.data(), kSignature, 8) != 0) return false;
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return false;
  std::unique_ptr<z_stream, int (*)(z_stream*)> zs(&z, inflateEnd);
  bool stream_end = false, first = true;
  std::vector<uint8_t> sink(1 << 16);
  for (size_t at = 8; at + 12 <= b.size();) {
    const uint32_t length = bigEndian32(&b[at]);
    if (length > b.size() - at - 12) return false;
    const uint8_t* type = &b[at + 4];
    const uint8_t* data = type + 4;
    const uLong crc = crc32(crc32(0, nullptr, 0), type, uInt(length + 4));
    if (crc != bigEndian32(data + length)) return false;
    const std::string name(reinterpret_cast<const char*>(type), 4);
    if (first != (name == "IHDR")) return false;
    first = false;
    if (name == "IDAT" && !stream_end) {
      z.next_in = const_cast<uint8_t*>(data);
      z.avail_in = length;
      while (z.avail_in > 0 && !stream_end) {
        z.next_out = sink.data();
        z.avail_out = uInt(sink.size());
        const int rc = inflate(&z, Z_NO_FLUSH);
        if (rc == Z_STREAM_END) stream_end = true;
        else if (rc != Z_OK) return false;
      }
    }
    if (name == "IEND") return stream_end && at + 12 == b.size();
    at += 12 + length;
  }
  return false;
}

std::string lowerExtension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

}  // namespace

bool fileIsComplete(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  try {
    const std::vector<uint8_t> bytes = readFileBytes(path);
    const std::string ext = lowerExtension(path);
    if (ext == ".png") return pngIsComplete(bytes);
    if (ext == ".json") return nlohmann::json::accept(bytes.begin(), bytes.end());
    if (ext == ".yaml" || ext == ".yml") {
      parseYaml(path, std::string(bytes.begin(), bytes.end()));
      return !bytes.empty();
    }
    return !bytes.empty();
  } catch (const Error&) {
    return false;
  }
}

}  // namespace vklabel::io
