#pragma once
// Whole-file reads and atomic writes. Every failure throws vklabel::Error naming the file and the
// system's reason.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace vklabel::io {

std::vector<uint8_t> readFileBytes(const std::string& path);
// The file as text, bytes unchanged (no newline or encoding conversion).
std::string readTextFile(const std::string& path);

// Writes to "<path>.tmp-<pid>" and renames, so a killed process never leaves a half file.
void writeFileAtomic(const std::string& path, const void* data, size_t size);

// For writers that stream into the temporary file themselves (KlgWriter): the temporary path for
// `path`, and the last step of writeFileAtomic. commitTempFile closes `file`; when `wrote` is false
// (write_errno says why) or the close fails, it removes `tmp` and throws, else renames it to `path`.
std::string tempPathFor(const std::string& path);
void commitTempFile(std::FILE* file, const std::string& tmp, const std::string& path, bool wrote, int write_errno);

}  // namespace vklabel::io
