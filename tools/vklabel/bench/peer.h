// Peers run in the same benchmark run as vklabel (bench render --pyrender, bench fuse --open3d),
// so both see the same machine: this one is shared, and its speed drifts by tens of percent.
#pragma once

#include <string>
#include <sys/types.h>
#include <vector>

namespace vklabel::cli {

// /proc/loadavg's first three fields and the hardware threads, to print beside a measurement.
std::string loadAverage();

// A peer's process (a shell command line, stderr merged into stdout), each line of its output
// echoed indented as it comes. The caller may hold it at marker lines and send it lines: a
// stepped peer (bench fuse --interleave) waits on its stdin between runs of frames, so that
// both sides take turns on the same machine.
class PeerProcess {
 public:
  // `scan_format`: an sscanf format with one %lf, the peer's result (see result()).
  PeerProcess(std::string name, const std::string& cmd, const char* scan_format);
  ~PeerProcess();  // a peer still running (an error on the caller's side) is killed
  PeerProcess(const PeerProcess&) = delete;
  PeerProcess& operator=(const PeerProcess&) = delete;

  // Reads (and echoes) output up to and including the next line that starts with `prefix`;
  // false when the output ended first.
  bool readUntil(const std::string& prefix);
  // Writes one line to the peer's stdin; fails, naming the peer, when it has gone.
  void send(const std::string& line);
  // Closes its stdin, reads the rest, waits for it; fails when it exits non-zero or printed no
  // line matching the scan format. Returns the first match.
  double finish();
  const std::vector<std::string>& lines() const { return lines_; }  // all output so far

 private:
  bool readLine();

  std::string name_, cmd_;
  const char* scan_format_;
  pid_t pid_ = -1;
  int to_peer_ = -1;
  FILE* from_peer_ = nullptr;
  std::vector<std::string> lines_;
  double value_ = 0.0;
  bool found_ = false;
};

// Runs `cmd` to its end (PeerProcess, nothing sent) and returns its result.
double runPeer(const std::string& name, const std::string& cmd, const char* scan_format);

}  // namespace vklabel::cli
