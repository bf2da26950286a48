#include "tools/vklabel/bench/peer.h"

#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "core/types/error.h"

namespace vklabel::cli {

std::string loadAverage() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  if (!(f >> a >> b >> c)) return "unknown";
  return a + " " + b + " " + c + " (1, 5, 15 min; " + std::to_string(std::thread::hardware_concurrency()) +
         " hardware threads)";
}

PeerProcess::PeerProcess(std::string name, const std::string& cmd, const char* scan_format)
    : name_(std::move(name)), cmd_(cmd), scan_format_(scan_format) {
  std::printf("%s peer: %s\n", name_.c_str(), cmd.c_str());
  std::fflush(stdout);
  int in[2], out[2];
  VKL_CHECK(::pipe(in) == 0 && ::pipe(out) == 0) << "cannot run the " << name_ << " peer: " << std::strerror(errno);
  pid_ = ::fork();
  VKL_CHECK(pid_ >= 0) << "cannot run the " << name_ << " peer: " << std::strerror(errno);
  if (pid_ == 0) {
    ::dup2(in[0], 0);
    ::dup2(out[1], 1);
    ::dup2(out[1], 2);
    for (int fd : {in[0], in[1], out[0], out[1]}) ::close(fd);
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(in[0]);
  ::close(out[1]);
  to_peer_ = in[1];
  from_peer_ = ::fdopen(out[0], "r");
}

PeerProcess::~PeerProcess() {
  if (to_peer_ >= 0) ::close(to_peer_);
  if (from_peer_) std::fclose(from_peer_);
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    ::waitpid(pid_, nullptr, 0);
  }
}

bool PeerProcess::readLine() {
  char* buf = nullptr;  // getline: lines of any length
  size_t size = 0;
  const ssize_t n = from_peer_ ? ::getline(&buf, &size, from_peer_) : -1;
  std::string line = n > 0 ? std::string(buf, size_t(n)) : std::string();
  std::free(buf);
  if (n <= 0) return false;
  if (line.back() == '\n') line.pop_back();
  std::printf("  | %s\n", line.c_str());
  std::fflush(stdout);
  if (!found_) found_ = std::sscanf(line.c_str(), scan_format_, &value_) == 1;
  lines_.push_back(std::move(line));
  return true;
}

bool PeerProcess::readUntil(const std::string& prefix) {
  while (readLine())
    if (lines_.back().rfind(prefix, 0) == 0) return true;
  return false;
}

void PeerProcess::send(const std::string& line) {
  // A peer that has exited closes the pipe; report that instead of dying of SIGPIPE.
  struct sigaction ignore {}, old {};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGPIPE, &ignore, &old);
  const std::string s = line + "\n";
  const bool ok = to_peer_ >= 0 && ::write(to_peer_, s.data(), s.size()) == ssize_t(s.size());
  ::sigaction(SIGPIPE, &old, nullptr);
  VKL_CHECK(ok) << "the " << name_ << " peer stopped reading its input: " << cmd_;
}

double PeerProcess::finish() {
  ::close(to_peer_);
  to_peer_ = -1;
  while (readLine()) {
  }
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  VKL_CHECK(code == 0) << name_ << " peer failed (exit status " << code << "): " << cmd_;
  VKL_CHECK(found_) << name_ << " peer printed no line matching '" << scan_format_ << "': " << cmd_;
  return value_;
}

double runPeer(const std::string& name, const std::string& cmd, const char* scan_format) {
  return PeerProcess(name, cmd, scan_format).finish();
}

}  // namespace vklabel::cli
