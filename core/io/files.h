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

// Writes to "<path>.tmp-<pid>", fsyncs and renames, so neither a killed process nor a power loss
// leaves a half file under `path`.
void writeFileAtomic(const std::string& path, const void* data, size_t size);

// For writers that stream into the temporary file themselves (KlgWriter): the temporary path for
// `path`, and the last step of writeFileAtomic. commitTempFile closes `file`; when `wrote` is false
// (write_errno says why) or the close fails, it removes `tmp` and throws, else renames it to `path`.
std::string tempPathFor(const std::string& path);
void commitTempFile(std::FILE* file, const std::string& tmp, const std::string& path, bool wrote, int write_errno);

// Whether the file is whole, for a resume that counts it as done: a PNG's chunks are all there
// with their CRCs, from IHDR to IEND, and its image data is one complete zlib stream; a .json or
// .yaml file parses; any other file is not empty. False when it is missing.
bool fileIsComplete(const std::string& path);

}  // namespace vklabel::io
