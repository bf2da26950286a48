#include "tools/vklabel/peer.h"

#include <cstdio>
#include <fstream>
#include <thread>

#include "core/types/error.h"

namespace vklabel::cli {

std::string loadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  if (!(f >> a >> b >> c)) return "unknown";
  return a + " " + b + " " + c + " (1, 5, 15 min; " + std::to_string(std::thread::hardware_concurrency()) +
         " hardware threads)";
}

double runPeer(const std::string& name, const std::string& cmd, const char* scan_format) {
  std::printf("%s peer: %s\n", name.c_str(), cmd.c_str());
  std::fflush(stdout);
  FILE* pipe = ::popen((cmd + " 2>&1").c_str(), "r");
  VKL_CHECK(pipe) << "cannot run the " << name << " peer: " << cmd;
  double value = 0.0;
  bool found = false;
  char line[1024];
  while (std::fgets(line, sizeof(line), pipe)) {
    std::printf("  | %s", line);
    std::fflush(stdout);
    if (!found) found = std::sscanf(line, scan_format, &value) == 1;
  }
  const int status = ::pclose(pipe);
  VKL_CHECK(status == 0) << name << " peer failed (exit status " << status << "): " << cmd;
  VKL_CHECK(found) << name << " peer printed no line matching '" << scan_format << "': " << cmd;
  return value;
}

}  // namespace vklabel::cli
