#pragma once
// Child processes for batch workers (POSIX). A worker gets its own process group and the stages
// it starts stay in it, so killing a worker's group (`kill -- -PID`) ends the stage it runs too.
#include <string>
#include <sys/types.h>
#include <vector>

namespace vklabel::batch {

enum class ProcessGroup { Own, Inherit };
// Starts argv[0] (a path) with argv; stdout and stderr appended to `log` (created with its
// folder), or inherited when `log` is empty. Throws vklabel::Error when it cannot start.
pid_t spawnProcess(const std::vector<std::string>& argv, const std::string& log, ProcessGroup group);
// Waits for `pid` (-1: any child); returns the child's pid and sets *status to its exit status,
// 128 + signal when a signal ended it. With `interruptible`, returns 0 instead once a SIGINT or
// SIGTERM was noted by a util::InterruptScope (the caller stops its children).
pid_t waitProcess(pid_t pid, int* status, bool interruptible = false);
// Runs argv to the end with stdout captured into *out (stderr inherited); returns the exit status.
int runCaptured(const std::vector<std::string>& argv, std::string* out);
// Whether a process with this id exists on this machine.
bool processAlive(pid_t pid);
std::string hostName();
// A shell word: 'text' with embedded quotes escaped.
std::string shellQuote(const std::string& s);

}  // namespace vklabel::batch
