#include "tests/support/test_support.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>

namespace vklabel::test {

std::filesystem::path dataDir() {
  if (const char* env = std::getenv("VKLABEL_DATA"); env && *env) return env;
  return VKLABEL_DEFAULT_DATA_DIR;
}

std::filesystem::path dataPath(const std::string& relative) {
  std::filesystem::path p = dataDir() / relative;
  if (std::filesystem::exists(p)) return p;
  // Tests skip when data is missing on a developer's machine; CI always has ../shared/data, so
  // there a missing file is a failure, never a silent skip.
  if (const char* ci = std::getenv("CI"); ci && *ci)
    ADD_FAILURE() << "CI " << missingDataReason(relative);
  return {};
}

std::string missingDataReason(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::absolute(dataDir() / relative).lexically_normal();
  return "needs test data " + p.string() + " (set VKLABEL_DATA to the shared data folder; see its README.md)";
}

std::filesystem::path freshOutputDir(const std::string& name) {
  std::filesystem::path p = std::filesystem::path(VKLABEL_TEST_OUTPUT_DIR) / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

std::string vklabelBinary() { return VKLABEL_BINARY; }

std::string testDevice() {
  const char* device = std::getenv("VKLABEL_TEST_DEVICE");
  return device && *device ? device : "llvmpipe";
}

std::string vklabelOnTestDevice() { return vklabelBinary() + " --device '" + testDevice() + "'"; }

std::string runVklabel(const std::string& args, int* rc) {
  std::string out;
  *rc = runCommand(vklabelOnTestDevice() + " " + args, &out);
  return out;
}

int runCommand(const std::string& command, std::string* output) {
  std::string cmd = command + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buf;
  std::string out;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  int status = pclose(pipe);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace vklabel::test
